"""Independent reference solutions used by several test modules."""
import numpy as np
from scipy.integrate import solve_ivp


def reference_theta3(crane, command, time, y0=None, rtol=1e-12, atol=1e-14):
    """theta3 from scipy's adaptive DOP853, restarted at every breakpoint of the command.

    Uses the plant's public ``rhs`` (the nonlinear model proved in test_plants.py) and the
    command's own acceleration function, one crane at a time.
    """
    n = crane.n_states
    y = np.zeros(n) if y0 is None else np.asarray(y0, float)
    bp = [b for b in command.breakpoints if b < time[-1]] + [time[-1]]
    angles = np.empty((n // 2, time.size))
    for a, b in zip(bp[:-1], bp[1:]):
        mid = 0.5 * (a + b)
        acc, jerk = command.segment_values(np.array([a]))
        acc, jerk = (float(acc[0]), float(jerk[0])) if mid < command.end_time else (0.0, 0.0)
        sol = solve_ivp(lambda t, x: crane.rhs(x, acc + jerk * (t - a)), (a, b), y,
                        method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        y = sol.y[:, -1]
        m = (time >= a) & (time <= b)
        angles[:, m] = sol.sol(time[m])[: n // 2]
    if n == 2:
        return angles[0]
    return crane.payload_angle(angles[0], angles[1])
