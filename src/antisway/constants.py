"""Numbers the whole product shares, defined once."""

#: Standard gravity, the default everywhere, m/s^2.
STANDARD_GRAVITY = 9.81
#: Times closer than this are one instant (breakpoints, impulse times), s.
TIME_MERGE = 1e-12
