"""Command smoothers against closed forms computed here, not by the library."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.shapers import (
    FAMILIES,
    design,
    multimode,
    triangle_smoother,
    uniform_smoother,
)


def _residual(times, amps, w, zeta=0.0):
    """|sum A_i exp((zeta w + i w_d)(t_i - t_n))| by a plain loop."""
    wd = w * np.sqrt(1 - zeta * zeta)
    total = 0j
    for t, a in zip(times, amps):
        total += a * np.exp((zeta * w + 1j * wd) * (t - times[-1]))
    return abs(total)


def _comb(w, w0, n):
    """The undamped n-tap moving average's residual, |sin(pi w/w0) / (n sin(pi w/(n w0)))|."""
    x = np.pi * w / w0
    return abs(np.sin(x) / (n * np.sin(x / n)))


@settings(max_examples=60, deadline=None)
@given(w0=st.floats(0.05, 50), zeta=st.floats(0, 0.4), taps=st.integers(3, 40))
def test_zero_residual_at_the_design_mode_for_any_damping(w0, zeta, taps):
    for s in (uniform_smoother(w0, zeta, taps), triangle_smoother(w0, zeta, taps)):
        assert abs(s.amplitudes.sum() - 1) < 1e-12 and np.all(s.amplitudes > 0)
        assert _residual(s.times, s.amplitudes, w0, zeta) < 1e-10


@settings(max_examples=60, deadline=None)
@given(w0=st.floats(0.1, 20), ratio=st.floats(1.05, 5.5))
def test_the_undamped_residual_is_the_comb_formula_and_the_triangle_its_square(w0, ratio):
    w = ratio * w0
    u, tri = uniform_smoother(w0), triangle_smoother(w0)
    expected = _comb(w, w0, 12)
    assert float(u.residual_vibration(w)) == pytest.approx(expected, abs=1e-12)
    assert float(tri.residual_vibration(w)) == pytest.approx(expected ** 2, abs=1e-12)


def test_zeros_at_every_multiple_and_low_pass_between():
    w0 = 1.3
    s = triangle_smoother(w0)
    for m in range(1, 6):
        assert _residual(s.times, s.amplitudes, m * w0) < 1e-10
    w = np.linspace(1.0, 5.0, 400) * w0
    # above the design frequency the triangle never exceeds (1 / (12 sin(pi w / 12 w0)))^2
    bound = (1.0 / (12 * np.sin(np.pi * w / (12 * w0)))) ** 2
    assert np.all(s.residual_vibration(w) <= bound + 1e-12)
    assert np.max(s.residual_vibration(w[w > 1.2 * w0])) < 0.07


def test_smoothers_are_registered_families_and_shape_several_modes():
    assert {"uniform-smoother", "triangle-smoother"} <= set(FAMILIES)
    s = design("uniform-smoother", 2.0)
    assert s.duration == pytest.approx(2 * np.pi / 2.0 * 11 / 12)
    both = multimode("triangle-smoother", [0.8, 2.9], 0.0, prune_tol=None)
    for w in (0.8, 2.9, 1.6, 5.8):
        assert _residual(both.times, both.amplitudes, w) < 1e-9


@pytest.mark.parametrize("bad, name", [(dict(omega=float("nan")), "omega"),
                                       (dict(omega=1.0, zeta=1.0), "zeta"),
                                       (dict(omega=1.0, taps=1), "taps")])
def test_bad_parameters_are_refused_by_name(bad, name):
    with pytest.raises(ValueError, match=name):
        uniform_smoother(**bad)
