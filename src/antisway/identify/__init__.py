"""Identification from measured swing logs: logs read as they come (``logs``), the bounded
periodogram (``periodogram``) and the fit of the swing's modes (``fit``), whose public
names this package also carries."""
from .fit import (
    JITTER_BAND,
    MAX_FIT_SAMPLES,
    MIN_CYCLES,
    SWING_HZ_MAX,
    Z95,
    ZETA_SWING_MAX,
    Identified,
    LogError,
    LogFit,
    correction_factors,
    encoder_jitter,
    identify,
    identify_log,
)

__all__ = ["LogError", "Identified", "LogFit", "identify", "identify_log", "correction_factors",
           "SWING_HZ_MAX", "ZETA_SWING_MAX", "MIN_CYCLES", "MAX_FIT_SAMPLES", "Z95",
           "encoder_jitter", "JITTER_BAND"]
