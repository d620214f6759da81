"""Numbers the whole product shares, defined once."""

__all__ = ["STANDARD_GRAVITY", "TIME_MERGE", "OMEGA_RANGE", "MAX_BAND_RATIO", "LENGTH_RANGE",
           "MAX_MASS", "MAX_LAG", "TABLE_POINTS", "PLAN_POINTS", "CONTROL_MODES", "ENGAGE_WHEN", "FEEDBACK_LAWS",
           "FEEDFORWARDS", "ROPE_SOURCES", "REGULATE", "QUICK_STOP_HOLDS", "MAX_JERK_SAMPLES", "SWAY_SENSOR_KINDS", "SENSOR_POINTS", "ACT_ABOVE", "ACT_BELOW"]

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
#: Longest speed-loop lag of a drive, s.
MAX_LAG = 5.0
#: Rope lengths the designs are tabulated at over a hoisting range, by default.
TABLE_POINTS = 8
#: Rope lengths the drive's planned moves are tabulated at by default.
PLAN_POINTS = 8

# The choices of the crane file's [sensor] and [control] sections, listed once. Their owners
# (antisway.control) sit above the crane file's parser, so both take them from here.
#: The drive's regulator starts above this swing beyond the model's, and hands back below
#: the second, by default, m at the hook.
ACT_ABOVE, ACT_BELOW = 0.05, 0.02
#: What the controller does: the feedforward alone, the feedback alone, or both.
CONTROL_MODES = ("feedforward", "feedback", "both")
#: When the feedback starts to act on top of a feedforward.
ENGAGE_WHEN = ("after_move", "always")
#: The feedback laws.
FEEDBACK_LAWS = ("lqr", "mpc")
#: What the controller's feedforward is: the planned move or a shaped one.
FEEDFORWARDS = ("plan", "shaper")
#: Where the rope-following shaper takes the rope length from.
ROPE_SOURCES = ("planned", "measured")
#: The most samples the runtime controller averages its set-points over for a jerk limit.
MAX_JERK_SAMPLES = 1000
#: What the feedback holds on target under a steady push: the trolley (the load hangs
#: deflected), or the load (the trolley stands off against the push).
REGULATE = ("trolley", "load")
#: What a held quick stop does once the trolley rests: damp the swing it left, or stand still.
QUICK_STOP_HOLDS = ("damp", "still")
#: Sway sensors: an offset of a point from under the trolley, or the rope's angle.
SWAY_SENSOR_KINDS = ("offset", "angle")
#: The point an offset sensor sees.
SENSOR_POINTS = ("hook", "top", "centre")
