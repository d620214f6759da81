"""Code for the drive: the shaper and the plan table in C (``c_shaper``), the runtime
controller in C (``c_runtime``), and that C compiled and called from Python
(``compiled``)."""

__all__: list = []
