"""The planner: the fastest sway-free move within drive limits (``plan``), its linear
programmes (``programme``) and the residual's gradient on the nonlinear chain
(``sensitivity``)."""

__all__: list = []
