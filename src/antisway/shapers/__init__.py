"""Input shapers: the Shaper value type, the families, multi-mode, robust and digital design.

``FAMILIES`` is the registry the CLI and the studies look families up in by name.
"""
from .digital import discretization_report, discretize, shape_sampled
from .families import mzv, zv, zvd, zvdd, zvddd
from .following import FollowingModes, FollowingStream
from .optimal import (
    band,
    box_frequency_bands,
    min_duration_shaper,
    robust_box,
    si,
    worst_residual_over_box,
)
from .catalogue import (
    FALLBACK_FAMILY,
    FAMILIES,
    Family,
    design,
    design_for_crane,
    get_family,
    multimode,
    single_mode_family,
)
from .residual import residual_vibration
from .shaper import Shaper
from .smoothers import triangle_smoother, uniform_smoother
from .streaming import DigitalFilter, ShaperTable, StreamingShaper


def ei(omega, zeta: float = 0.0, vtol: float = 0.05) -> Shaper:
    """Extra-insensitive shaper (exact undamped form; damped solved exactly), rad/s."""
    return FAMILIES["ei"].design(omega, zeta, vtol)


def ei2(omega, zeta: float = 0.0, vtol: float = 0.05) -> Shaper:
    """Two-hump extra-insensitive shaper, rad/s."""
    return FAMILIES["ei2"].design(omega, zeta, vtol)


def ei3(omega, zeta: float = 0.0, vtol: float = 0.05) -> Shaper:
    """Three-hump extra-insensitive shaper, rad/s."""
    return FAMILIES["ei3"].design(omega, zeta, vtol)


def um_zv(omega, zeta: float = 0.0) -> Shaper:
    """Unity-magnitude ZV shaper (amplitudes 1, -1, 1), rad/s."""
    return FAMILIES["um-zv"].design(omega, zeta)


__all__ = ["Shaper", "FAMILIES", "Family", "get_family", "design", "multimode",
           "design_for_crane", "single_mode_family", "FALLBACK_FAMILY",
           "zv", "zvd", "zvdd", "zvddd", "mzv", "ei", "ei2", "ei3", "um_zv", "si",
           "min_duration_shaper", "band", "robust_box", "box_frequency_bands",
           "worst_residual_over_box", "discretize", "discretization_report", "shape_sampled",
           "residual_vibration", "StreamingShaper", "DigitalFilter", "ShaperTable",
           "uniform_smoother", "triangle_smoother", "FollowingModes", "FollowingStream"]
