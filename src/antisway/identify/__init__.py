"""Identification from measured swing logs: logs read as they come (``logs``), a camera's
frames in a faster log (``frames``), the free part of a log (``windows``), the bounded
periodogram (``periodogram``), the fit of a free swing's modes (``fit``) and a log taken
apart and fitted (``from_log``), whose public names this package also carries."""
from .fit import (
    MAX_FIT_SAMPLES,
    MIN_CYCLES,
    SWING_HZ_MAX,
    Z95,
    ZETA_SWING_MAX,
    Identified,
    LogError,
    correction_factors,
    identify,
)
from .from_log import Harmonic, LogFit, RopeFit, identify_log
from .windows import JITTER_BAND, encoder_jitter

__all__ = ["LogError", "Identified", "LogFit", "RopeFit", "Harmonic", "identify", "identify_log",
           "correction_factors", "SWING_HZ_MAX", "ZETA_SWING_MAX", "MIN_CYCLES", "MAX_FIT_SAMPLES",
           "Z95", "encoder_jitter", "JITTER_BAND"]
