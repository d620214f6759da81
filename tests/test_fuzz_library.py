"""Library fuzzing: every public function and constructor, given NaN, inf, an empty array
or a wrongly shaped one in any numeric parameter, raises ``ValueError`` naming it.

A new public function is covered by adding one entry to ``API``: its callable, a valid
call, and the kind of each numeric parameter.
"""
import re
import warnings

import numpy as np
import pytest

from antisway import (
    Link,
    PendulumChain,
    PointMassCrane,
    SlenderPayloadCrane,
    Wind,
    build_plant,
    identify,
    motion,
    shapers,
)
from antisway.simulation import metrics
from antisway.planning import plan
from antisway.study import boundary, correction
from antisway.identify.logs import Log
from antisway.plants import rigged_rod
from antisway.simulation.simulate import simulate

NAN, INF = float("nan"), float("inf")
#: Bad values per parameter kind. "scalar": one number; "batch": a number or an array of
#: them (a batch of cranes); "vector": a 1-D array; "int": a count.
BAD = {
    "scalar": [NAN, INF, -INF, np.array([]), np.ones((2, 3))],
    "batch": [NAN, INF, np.array([]), np.array([[1.0, NAN]])],
    "vector": [np.array([NAN, 1.0]), np.array([INF, 1.0]), np.array([]), np.ones((2, 2, 2))],
    "int": [NAN, INF, -3, 2.5],
}


def _crane():
    return SlenderPayloadCrane(6.0, 3.0)


def _response():
    return simulate(PointMassCrane(4.0), motion.TrapezoidalMove(1.0, 3.0, 0.6), 10.0)


_T = np.arange(0, 20, 0.01)
#: (label, callable, valid keyword arguments, {parameter: kind})
API = [
    ("PointMassCrane", PointMassCrane, dict(rope_length=6.0, g=9.81, mass=1.0),
     {"rope_length": "batch", "g": "scalar", "mass": "batch"}),
    ("SlenderPayloadCrane", SlenderPayloadCrane, dict(rope_length=6.0, payload_length=3.0),
     {"rope_length": "batch", "payload_length": "batch", "g": "scalar", "payload_mass": "batch"}),
    ("PendulumChain.point_mass", PendulumChain.point_mass, dict(rope=6.0, mass=2.0),
     {"rope": "batch", "mass": "batch", "g": "scalar"}),
    ("PendulumChain.slender", PendulumChain.slender,
     dict(rope=6.0, payload_length=3.0, payload_mass=1e3, hook_mass=100.0),
     {"rope": "batch", "payload_length": "batch", "payload_mass": "batch", "hook_mass": "batch"}),
    ("PendulumChain.hook_and_load", PendulumChain.hook_and_load,
     dict(rope=6.0, hook_mass=200.0, rigging=2.0, load_mass=1e3),
     {"rope": "batch", "hook_mass": "batch", "rigging": "batch", "load_mass": "batch"}),
    ("PendulumChain.profile", PendulumChain.profile,
     dict(rope=6.0, payload_length=3.0, density=np.array([2.0, 1.5, 1.0])),
     {"rope": "batch", "payload_length": "batch", "density": "vector", "nodes": "int"}),
    ("Link", Link, dict(length=2.0, mass=1.0, inertia=0.1), {"length": "batch", "mass": "batch",
                                                            "inertia": "batch", "damping": "batch"}),
    ("build_plant", build_plant, dict(kind="slender", rope=6.0, length=3.0),
     {"rope": "batch", "length": "batch", "g": "scalar"}),
    ("Wind", Wind, dict(force=100.0, center=0.5), {"force": "scalar", "center": "scalar"}),
    ("zv", shapers.zv, dict(omega=1.5, zeta=0.0), {"omega": "scalar", "zeta": "scalar"}),
    ("zvd", shapers.zvd, dict(omega=1.5, zeta=0.0), {"omega": "scalar", "zeta": "scalar"}),
    ("zvdd", shapers.zvdd, dict(omega=1.5), {"omega": "scalar", "zeta": "scalar"}),
    ("mzv", shapers.mzv, dict(omega=1.5), {"omega": "scalar", "zeta": "scalar"}),
    ("ei", shapers.ei, dict(omega=1.5), {"omega": "scalar", "zeta": "scalar", "vtol": "scalar"}),
    ("ei2", shapers.ei2, dict(omega=1.5), {"omega": "scalar", "vtol": "scalar"}),
    ("um_zv", shapers.um_zv, dict(omega=1.5), {"omega": "scalar", "zeta": "scalar"}),
    ("uniform_smoother", shapers.uniform_smoother, dict(omega=1.5),
     {"omega": "scalar", "zeta": "scalar", "taps": "int"}),
    ("triangle_smoother", shapers.triangle_smoother, dict(omega=1.5), {"omega": "scalar"}),
    ("design", shapers.design, dict(name="zvd", omega=1.5), {"omega": "scalar", "zeta": "scalar"}),
    ("si", shapers.si, dict(omega_lo=1.0, omega_hi=1.5),
     {"omega_lo": "scalar", "omega_hi": "scalar", "vtol": "scalar", "zeta": "scalar"}),
    ("multimode", shapers.multimode, dict(family="zvd", omegas=np.array([1.0, 2.5])),
     {"omegas": "vector", "zeta": "scalar", "prune_tol": "scalar"}),
    ("band", shapers.band, dict(omega_lo=1.0, omega_hi=2.0),
     {"omega_lo": "scalar", "omega_hi": "scalar", "samples": "int"}),
    ("Shaper", shapers.Shaper, dict(times=np.array([0.0, 1.0]), amplitudes=np.array([0.5, 0.5])),
     {"times": "vector", "amplitudes": "vector"}),
    ("discretize", shapers.discretize, dict(shaper=shapers.zvd(1.5), dt=0.01), {"dt": "scalar"}),
    ("residual_vibration", shapers.residual_vibration,
     dict(times=np.array([0.0, 1.0]), amplitudes=np.array([0.5, 0.5]), omega=1.5),
     {"times": "vector", "amplitudes": "vector", "omega": "batch", "zeta": "scalar"}),
    ("robust_box", shapers.robust_box, dict(crane=_crane(), spread=0.1),
     {"spread": "scalar", "vtol": "scalar", "zeta": "scalar"}),
    ("box_frequency_bands", shapers.box_frequency_bands, dict(crane=_crane(), spread=0.1),
     {"spread": "scalar", "samples": "int"}),
    ("StreamingShaper", shapers.StreamingShaper, dict(shaper=shapers.zvd(1.5), dt=0.01),
     {"dt": "scalar", "max_generations": "int"}),
    ("DigitalFilter", shapers.DigitalFilter,
     dict(delays=np.array([0, 10]), gains=np.array([0.5, 0.5]), dt=0.01),
     {"delays": "vector", "gains": "vector", "dt": "scalar"}),
    ("ShaperTable", shapers.ShaperTable,
     dict(ropes=np.array([4.0, 8.0]), times=np.array([[0.0, 1.0], [0.0, 1.4]]),
          amplitudes=np.array([[0.5, 0.5], [0.5, 0.5]])), {"ropes": "vector"}),
    ("TrapezoidalMove", motion.TrapezoidalMove, dict(distance=2.0, move_time=4.0, accel_time=1.0),
     {"distance": "scalar", "move_time": "scalar", "accel_time": "scalar"}),
    ("SCurveMove", motion.SCurveMove,
     dict(distance=2.0, move_time=4.0, accel_time=1.0, jerk_time=0.2),
     {"distance": "scalar", "move_time": "scalar", "accel_time": "scalar", "jerk_time": "scalar"}),
    ("HoistMove", motion.HoistMove,
     dict(start_length=10.0, end_length=4.0, move_time=8.0, accel_time=1.0),
     {"start_length": "scalar", "end_length": "scalar", "move_time": "scalar",
      "accel_time": "scalar", "start": "scalar"}),
    ("simulate", simulate,
     dict(crane=PointMassCrane(4.0), command=motion.TrapezoidalMove(1.0, 3.0, 0.6), t_end=10.0),
     {"t_end": "scalar", "dt": "scalar", "max_phase_step": "scalar"}),
    ("residual_swing", metrics.residual_swing, dict(response=_response(), window=5.0),
     {"window": "scalar"}),
    ("settling_time", metrics.settling_time, dict(response=_response(), threshold=0.01),
     {"threshold": "scalar"}),
    ("suppression_rate", metrics.suppression_rate, dict(residual=0.1, baseline=0.5),
     {"residual": "batch", "baseline": "batch"}),
    ("rigid_body_time", plan.rigid_body_time, dict(distance=12.0, v_max=1.0, a_max=0.5),
     {"distance": "scalar", "v_max": "scalar", "a_max": "scalar"}),
    ("plan_move", plan.plan_move,
     dict(crane=_crane(), distance=12.0, v_max=1.0, a_max=0.5, tolerance=0.01,
          sample_time=0.01), {"distance": "scalar", "v_max": "scalar", "a_max": "scalar",
                              "tolerance": "scalar", "sample_time": "scalar",
                              "jerk_max": "scalar", "correction": "vector"}),
    ("SCurveMove.from_limits", motion.SCurveMove.from_limits,
     dict(distance=12.0, v_max=1.0, a_max=0.4, jerk_max=0.5),
     {"distance": "scalar", "v_max": "scalar", "a_max": "scalar", "jerk_max": "scalar"}),
    ("corrected_lengths", plan.corrected_lengths, dict(crane=_crane(), factors=np.array([0.95, 1.02])),
     {"factors": ("vector", "correction")}),
    ("identify", identify.identify, dict(t=_T, theta=0.1 * np.cos(1.3 * _T), modes=1),
     {"t": "vector", "theta": "vector", "modes": "int"}),
    ("grid_axis", boundary.grid_axis, dict(lo=1.0, hi=5.0, step=0.5, name="rope"),
     {"lo": ("scalar", "rope minimum"), "hi": ("scalar", "rope maximum"),
      "step": ("scalar", "rope step")}),
    ("boundary.sweep", boundary.sweep, dict(rope=np.array([2.0, 3.0]), payload=np.array([1.0]), threshold_deg=10.0),
     {"rope": "vector", "payload": "vector", "threshold_deg": "scalar", "duration": "scalar",
      "dt": "scalar"}),
    ("calibrate", correction.calibrate, dict(rope=np.array([6.0]), payload=np.array([3.0])),
     {"rope": "vector", "payload": "vector", "chunk": "int"}),
    ("sample_times", correction.sample_times, dict(n=100, dt=0.01), {"n": "int", "dt": "scalar"}),
    ("rigged_rod", rigged_rod, dict(rope=8.0, hook_mass=500.0, rigging=2.0, length=6.0, mass=3e3),
     {"rope": "batch", "hook_mass": "batch", "rigging": "batch", "length": "batch",
      "mass": "batch"}),
    ("design_for_crane", shapers.design_for_crane,
     dict(family="zvd", crane=SlenderPayloadCrane(6.0, 3.0), factors=np.array([1.0, 1.0])),
     {"zeta": "scalar", "vtol": ("scalar", "vtol"), "factors": "vector"}),
    ("identify_log", lambda t, theta, **kw: identify.identify_log(Log(t, theta, None, None, 0, {}), **kw),
     dict(t=_T, theta=0.1 * np.cos(1.3 * _T)), {"band": ("vector", "band")}),
]
def _kind_and_name(spec, param):
    """A parameter's kind, and the words its error must contain (its name by default)."""
    return spec if isinstance(spec, tuple) else (spec, param)


CASES = [pytest.param(fn, valid, _kind_and_name(spec, param)[1], param, bad,
                      id=f"{label}-{param}-{i}")
         for label, fn, valid, params in API for param, spec in params.items()
         for i, bad in enumerate(BAD[_kind_and_name(spec, param)[0]])]


def test_every_valid_call_succeeds():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for label, fn, valid, _ in API:
            fn(**valid)


@pytest.mark.parametrize("fn, valid, named, param, bad", CASES)
def test_bad_numbers_are_refused_naming_the_parameter(fn, valid, named, param, bad):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused, not computed through with a warning
        with pytest.raises(ValueError) as err:
            fn(**{**valid, param: bad})
    words = re.split(r"[_ ]", named)
    pattern = r"[_ ]".join(map(re.escape, words))
    assert re.search(pattern, str(err.value), re.I), (named, str(err.value))
