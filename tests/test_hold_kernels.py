"""The held quick stop's plan (``antisway.control.hold_kernels``), checked apart from its
derivation: the plan played through an integration of the pendulum, the trolley and the
drive's first-order lag leaves them at rest; its time is a linear programme's quickest
on a fine grid; its angle is atan2's; and the phases of ``hold_rate``."""
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import linprog

from antisway.control.hold_kernels import hold_rate, quickest_plan, turn


def _transformed(e, ed, v, a, tau):
    """The kernel's inputs for a pendulum state (units of the module's docstring): the
    swing and speed the plan must take out when the drive lags by ``tau``."""
    z = complex(ed, e)
    z1 = (1 + 1j * tau) * z - a * tau
    return z1.real, z1.imag, v + a * tau


def _played(plan, e, ed, v, a, tau, tail=30.0):
    """The pendulum ``e'' = -e - a``, the trolley ``v' = a`` and the drive
    ``tau a' = alpha - a`` (``a = alpha`` without a lag) through the plan's bang-bang
    ``alpha`` and ``tail`` lags after it: the final (e, e', v, a)."""
    t_end, sg, s1, s2 = plan
    edges = [0.0, s1, s2, t_end]
    signs = [sg, -sg, sg]
    y = np.array([e, ed, v, a])
    for k in range(3):
        if edges[k + 1] <= edges[k]:
            continue
        y = _segment(y, signs[k], edges[k + 1] - edges[k], tau)
    if tau > 0.0:
        y = _segment(y, 0.0, tail * tau, tau)
    return y


def _segment(y, alpha, length, tau):
    def rhs(t, y):
        acc = y[3] if tau > 0.0 else alpha
        return [y[1], -y[0] - acc, acc, (alpha - y[3]) / tau if tau > 0.0 else 0.0]

    out = solve_ivp(rhs, (0.0, length), y, method="DOP853", rtol=1e-11, atol=1e-13)
    y = out.y[:, -1]
    if tau == 0.0:
        y[3] = 0.0
    return y


_state = dict(e=st.floats(-2.5, 2.5), ed=st.floats(-2.5, 2.5), v=st.floats(-0.5, 0.5),
              a=st.floats(-1.0, 1.0), tau=st.sampled_from([0.0, 0.1, 0.2, 0.4]))


@settings(max_examples=40, deadline=None)
@given(**_state)
def test_the_plan_played_leaves_the_swing_and_the_trolley_at_rest(e, ed, v, a, tau):
    """Any swing of up to 2.5 L with the trolley moving: the plan found, its arcs in order,
    its set-point within the speed limit, and played through the lagged drive it leaves the
    swing and the trolley's speed at rest (to 1e-6 of the swing's scale)."""
    a = a if tau > 0.0 else 0.0
    zr, zi, v0 = _transformed(e, ed, v, a, tau)
    assume(abs(zr) + abs(zi) + abs(v0) > 1e-6)  # at rest already: no plan, the damper
    plan = [0.0] * 6
    vmax = 3.0
    assert quickest_plan(zr, zi, v0, vmax, plan, 2)
    t_end, sg, s1, s2 = plan[2:]
    assert sg in (1.0, -1.0) and 0.0 <= s1 <= s2 <= t_end + 1e-9
    assert abs(v0 + sg * s1) <= vmax + 1e-9 and abs(v0 + sg * (s1 - (s2 - s1))) <= vmax + 1e-9
    end = _played(plan[2:], e, ed, v, a, tau)
    assert np.abs(end[:3]).max() <= 1e-6 * max(1.0, abs(zr) + abs(zi))


def _quickest_by_lp(zr, zi, v0, h=0.01, longest=8.0):
    """The shortest ``T`` (to ``h``) for which some ``|alpha| <= 1`` sampled every ``h``
    meets ``int exp(-i s) alpha = z``, ``int alpha = -v0`` (a linear programme's
    feasibility, bisected)."""
    def feasible(t_end):
        n = int(round(t_end / h))
        s = (np.arange(n) + 0.5) * h
        a_eq = np.vstack([np.cos(s) * h, -np.sin(s) * h, np.full(n, h)])
        res = linprog(np.zeros(n), A_eq=a_eq, b_eq=[zr, zi, -v0], bounds=[(-1.0, 1.0)] * n,
                      method="highs")
        return res.status == 0

    lo, hi = 0.0, longest
    if not feasible(hi):
        return math.inf
    while hi - lo > h:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


@settings(max_examples=12, deadline=None)
@given(e=st.floats(-2.0, 2.0), ed=st.floats(-2.0, 2.0), v=st.floats(-0.3, 0.3))
def test_the_plan_is_as_quick_as_any(e, ed, v):
    """Without a speed limit or a lag, the plan's time is the quickest any bounded rate
    sampled at 0.01 finds (a linear programme over every such rate, not only bang-bang
    ones), to the grid's resolution."""
    assume(abs(e) + abs(ed) + abs(v) > 1e-6)
    plan = [0.0] * 4
    assert quickest_plan(ed, e, v, 1.0e9, plan, 0)
    best = _quickest_by_lp(ed, e, v)
    assert best - 0.03 <= plan[0] <= best + 0.03


@given(angle=st.floats(-10.0, 10.0), scale=st.floats(1e-3, 1e3))
def test_turn_is_atan2_in_one_turn(angle, scale):
    want = math.atan2(math.sin(angle), math.cos(angle)) % (2.0 * math.pi)
    got = turn(scale * math.cos(angle), scale * math.sin(angle))
    assert 0.0 <= got < 2.0 * math.pi
    assert abs(math.remainder(got - want, 2.0 * math.pi)) <= 1e-12


def _hold_call(hold, err, lost=False, d=5.0, dt=0.01, omega=1.0):
    return hold_rate(7, 2, 4, [10.0, 1.5], err, omega, 0.4, 1.0, 0.2, d, dt, lost, 1.0, 0.3, 3.0,
                     0.4, hold)


def test_the_hold_plans_once_plays_its_arcs_then_damps():
    """A swing at rest: the first call plans and plays the first arc at ``a_max``; the rate
    keeps ``+-a_max`` until the plan's end, when the reference moves to where the
    set-points rest and the damper takes over; a lost sway signal sends no rate and asks
    for a new plan; no swing at all goes straight to the damper."""
    err = [0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # the hook 0.5 m out, everything else still
    hold = [1.0, 5.0, 3.0, 7.0] + [0.0] * 8
    first = _hold_call(hold, list(err))
    assert hold[4] == 1.0 and abs(first) == 0.4 and first == 0.4 * hold[7]
    t_end = hold[6]
    rates = [_hold_call(hold, list(err)) for _ in range(int(t_end / 0.01) + 1)]
    assert all(abs(r) == 0.4 for r in rates[:-2])
    assert sorted(set(np.sign(rates[:-2]))) == [-1.0, 1.0]  # both signs: three arcs
    assert hold[4] == 2.0 and hold[1] == 5.0  # the damper, about where the set-points rest
    moved = list(err)
    _hold_call(hold, moved, d=5.3)
    assert hold[1] == 5.0 and moved[4] == err[4]  # only at the plan's end
    assert _hold_call(hold, list(err), lost=True) == 0.0 and hold[4] == 0.0
    _hold_call(hold, list(err))  # planned again, for the limits in force
    assert hold[4] == 1.0 and hold[10:12] == [0.4, 1.0]
    calm = [1.0, 5.0, 3.0, 7.0] + [0.0] * 8
    _hold_call(calm, [0.0] * 7)
    assert calm[4] == 2.0


def test_a_swing_that_is_not_a_number_is_not_planned():
    hold = [1.0, 5.0, 3.0, 7.0] + [0.0] * 8
    rate = _hold_call(hold, [math.nan, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert hold[4] == 2.0 and math.isfinite(rate) and abs(rate) <= 0.4


@pytest.mark.parametrize("kernel", [quickest_plan, turn, hold_rate])
def test_the_kernels_are_of_the_one_source(kernel):
    from antisway.export.one_source import read, to_c

    assert f" {kernel.__name__}(" in to_c(read(kernel))
