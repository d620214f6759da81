"""Numbers the whole product shares, defined once."""

__all__ = ["STANDARD_GRAVITY", "TIME_MERGE", "OMEGA_RANGE", "MAX_BAND_RATIO", "LENGTH_RANGE",
           "MAX_MASS"]

#: Standard gravity, the default everywhere, m/s^2.
STANDARD_GRAVITY = 9.81
#: Times closer than this are one instant (breakpoints, impulse times), s.
TIME_MERGE = 1e-12
#: Mode frequencies a shaper may be designed for, rad/s: swing periods from 6 ms to 100 min.
OMEGA_RANGE = (1e-3, 1e3)
#: Widest band (omega_hi / omega_lo) a specified-insensitivity design accepts.
MAX_BAND_RATIO = 20.0
#: Lengths (m) and masses (kg) the command line and crane files accept: beyond them the
#: physics of a crane no longer applies and products of them overflow.
LENGTH_RANGE = (1e-3, 1e4)
MAX_MASS = 1e7
