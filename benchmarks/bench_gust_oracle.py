"""How fast any law could bring the load back after a gust: a lower bound to measure the
shipped laws against.

The example gantry at rest on the 11 m rope, the benchmark's gust (rising 2 s from 2 s,
gone 3 s later) on the load. An oracle that knows the gust in advance and the state
exactly drives the trolley (|a| <= a_max, |v| <= v_max, no lag) on the linear chain; a
linear programme (scipy's HiGHS) says whether it can hold the load within 50 mm of the
target from ``T`` s after the gust ends for 15 s and end with the trolley at rest, and
bisection finds the least ``T``. It is run with the oracle free from the start, and held
still until the shipped controller (the file's law, on the nonlinear chain with its
sensors) first acts on that gust.

    python benchmarks/bench_gust_oracle.py [force_n ...]      (default 4000 6000)
"""
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.linear_model import point_arms, sampled_model
from antisway.control.runtime import RUNTIME_STATUS, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import load

ROOT = Path(__file__).resolve().parents[1]
DT, HOLD, BAND, TARGET = 0.05, 15.0, 0.05, 5.0
GUST = ([0.0, 2.0, 4.0, 7.0, 1e9], [0.0, 0.0, 1.0, 0.0, 0.0])  # s, fraction of the force
GUST_END = 7.0


def _feasible(model, rows, force, settle, v_max, a_max, still_until):
    n_states = model.n_states
    Phi = np.asarray(model.Phi).reshape(n_states, n_states)
    G = np.asarray(model.Gamma).reshape(n_states)
    Gw = np.asarray(model.Gw).reshape(n_states)
    row_load, row_v = rows
    N = int(round((GUST_END + settle + HOLD) / DT))
    t = np.arange(N) * DT
    F = force * np.interp(t + 0.5 * DT, *GUST)
    free = np.zeros((N + 1, n_states))
    z = np.zeros(n_states)
    z[model.x_index] = TARGET
    free[0] = z
    for k in range(N):
        z = Phi @ z + Gw * F[k]
        free[k + 1] = z
    impulse = np.zeros((N, n_states))
    y = G.copy()
    for i in range(N):
        impulse[i] = y
        y = Phi @ y
    lag = np.arange(N + 1)[:, None] - 1 - np.arange(N)[None, :]
    seen = lag >= 0
    HL = np.where(seen, (impulse @ row_load)[np.clip(lag, 0, N - 1)], 0.0)
    HV = np.where(seen, (impulse @ row_v)[np.clip(lag, 0, N - 1)], 0.0)
    fl, fv = free @ row_load - TARGET, free @ row_v
    held = np.arange(N + 1) >= int(round((GUST_END + settle) / DT))
    A = np.vstack([HV[1:], -HV[1:], HL[held], -HL[held], HV[-1:], -HV[-1:]])
    b = np.concatenate([v_max - fv[1:], v_max + fv[1:], BAND - fl[held], BAND + fl[held],
                        1e-3 - fv[-1:], 1e-3 + fv[-1:]])
    bounds = [(0.0, 0.0) if tk < still_until else (-a_max, a_max) for tk in t]
    return linprog(np.zeros(N), A_ub=A, b_ub=b, bounds=bounds, method="highs").status == 0


def least_settle(cf, force, still_until=0.0, rope=11.0):
    """The least time after the gust ends the oracle holds the load within the band, s."""
    crane = cf.plant(rope)
    model = sampled_model(crane, 0.0, DT)
    n = model.n_links
    row_load = np.zeros(model.n_states)
    row_load[:n] = np.asarray(point_arms(crane, "centre")).reshape(-1)
    row_load[model.x_index] = 1.0
    row_v = np.zeros(model.n_states)
    row_v[model.x_index + 1] = 1.0
    args = (model, (row_load, row_v), force)
    lo, hi = 0.0, 40.0
    if not _feasible(*args, hi, cf.drive.v_max, cf.drive.a_max, still_until):
        return float("inf")
    while hi - lo > 0.25:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _feasible(*args, mid, cf.drive.v_max, cf.drive.a_max, still_until) else (mid, hi)
    return hi


def first_action(cf, force, rope=11.0):
    """When the drive's controller first acts on the benchmark's gust, s."""
    rd = runtime_design_of(cf)
    run = run_runtime(cf.plant(rope), RuntimeController(rd, TARGET, rope), rd, 1500,
                      lambda k, t, s: {"target": TARGET, "hoist_target": rope},
                      wind=gust_wind(force, GUST[0][1], 2.0, 3.0), start=TARGET, seed=2)
    acting = np.flatnonzero(run.status & RUNTIME_STATUS["acting"])
    return float(run.time[acting[0]]) if acting.size else float("inf")


def main():
    cf = load(ROOT / "examples" / "gantry-hoisting.toml")
    forces = [float(f) for f in sys.argv[1:]] or [4000.0, 6000.0]
    print("the least time after the gust ends that any law could hold the load within 50 mm "
          "(oracle, linear chain, no lag), s:")
    for force in forces:
        acts = first_action(cf, force)
        print(f"  {force / 1e3:g} kN: free from the start {least_settle(cf, force):.2f} s; "
              f"still until {acts:.2f} s, when the controller first acts, "
              f"{least_settle(cf, force, acts):.2f} s", flush=True)


if __name__ == "__main__":
    main()
