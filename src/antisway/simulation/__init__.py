"""Simulation: the step grid and RK8 tableau (``stepping``), the batched simulator of one
axis (``simulate``) and of two axes on the spatial chain (``spatial_sim``), and the
:class:`~antisway.simulation.response.Response` they return (``response``)."""

__all__: list = []
