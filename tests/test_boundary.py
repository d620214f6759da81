"""Applicability boundary on small grids, checked against direct computation."""
import numpy as np
import pytest
import scipy.linalg

from scipy.optimize import least_squares

from antisway.study.boundary import (TAU_BOUNDS, boundary_curve, fit_boundary, grid_axis,
                               reference_form, sweep, transition_points)

ROPE = grid_axis(1.0, 8.0, 0.5, "rope")
PAYLOAD = grid_axis(0.5, 12.0, 0.5, "payload")


@pytest.fixture(scope="module")
def result():
    return sweep(ROPE, PAYLOAD, 10.0)


def test_peak_equals_a_matrix_exponential_sweep(result):
    from antisway import SlenderPayloadCrane

    for i, j in [(0, 0), (4, 7), (10, 20), (14, 3)]:
        crane = SlenderPayloadCrane(ROPE[i], PAYLOAD[j])
        A, B = crane.linear_system()
        t = np.arange(3001) * 0.01
        # exact propagation by one matrix exponential per step
        step = scipy.linalg.expm(A * 0.01)
        x = B.copy()
        peak = 0.0
        for _ in t:
            th3 = crane.payload_angle(x[0], x[1])
            peak = max(peak, abs(x[0]), abs(x[1]), abs(th3))
            x = step @ x
        assert result.peak[i, j] == pytest.approx(peak, rel=1e-9)


def test_valid_region_shrinks_as_the_threshold_tightens():
    masks = [sweep(ROPE, PAYLOAD, thr).valid for thr in (14.0, 10.0, 8.0, 6.0)]
    counts = [m.sum() for m in masks]
    assert counts == sorted(counts, reverse=True) and counts[0] > counts[-1]
    for loose, tight in zip(masks, masks[1:]):
        assert np.all(loose | ~tight)  # everything valid under the tight threshold stays valid


def test_fit_separates_valid_and_invalid_within_one_grid_step(result):
    """Every point on the wrong side of the curve lies within one grid step of it, in the
    grid's own (Chebyshev) distance: the curve passes through the square of half-width one
    step around the point. (Vertically alone it cannot: the edge is steep and, at l = 4 m,
    not even monotone in lp.)"""
    fit = fit_boundary(result)
    L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
    predicted = LP > fit(L)
    wrong = predicted != result.valid
    assert fit.misclassified == int(wrong.sum())
    assert wrong.sum() < 0.02 * wrong.size
    step = 0.5
    for l, lp in zip(L[wrong], LP[wrong]):
        ll = np.linspace(l - step, l + step, 2001)
        assert np.min(np.maximum(np.abs(ll - l), np.abs(fit(ll) - lp))) <= step + 1e-9


def _cost(result, curve):
    """The fit's residuals, written again from its docstring, for any curve l -> lp."""
    ls, lps = transition_points(result)
    below, above = result.payload.min() - 0.25, result.payload.max() + 0.25
    all_valid = result.rope[result.valid.all(axis=1)]
    none_valid = result.rope[~result.valid.any(axis=1)]
    return np.concatenate([curve(ls) - lps, np.maximum(0, curve(all_valid) - below),
                           np.maximum(0, above - curve(none_valid))])


@pytest.mark.parametrize("grid", ["small", "paper"])
def test_fit_is_the_least_squares_optimum(result, grid):
    """No local fit of the five paper-form constants (scipy's trust-region reflective
    least squares, from a spread of starts) finds a lower cost than the profile search.
    (The paper form of the optimum itself cannot be evaluated: its c0 and c1 are of
    order 1e87 and cancel to the metre.)"""
    if grid == "paper":
        result = sweep(grid_axis(1.0, 35.0, 0.5, "rope"), grid_axis(0.5, 20.0, 0.5, "payload"),
                       10.0)
    fit = fit_boundary(result)
    ours = _cost(result, fit)
    assert np.sqrt(np.mean(ours[:transition_points(result)[0].size] ** 2)) == \
        pytest.approx(fit.rmse, rel=1e-9)
    lo, hi = [0, 0, TAU_BOUNDS[0], 0, TAU_BOUNDS[0]], [np.inf, np.inf, TAU_BOUNDS[1], np.inf, TAU_BOUNDS[1]]
    rng = np.random.default_rng(3)
    for _ in range(12):
        t1, t2 = np.sort(np.exp(rng.uniform(np.log(0.05), np.log(50), 2)))
        x0 = [20 * rng.random() + 10, 10 * rng.random(), t1, 10 * rng.random(), t2]
        sol = least_squares(lambda x: _cost(result, lambda l: boundary_curve(l, *x)), x0,
                            bounds=(lo, hi))
        assert ours @ ours <= 2 * sol.cost * (1 + 1e-9)


def test_reference_form_is_the_same_curve():
    c = {"c0": 6620.9, "c1": 6598.1, "tau1": 0.25223, "c2": 33.5, "tau2": 2.8609}
    r = reference_form(c, 2.0)
    l = np.linspace(0.5, 30, 40)
    ours = r["level"] + r["amp1"] * np.exp(-(l - 2) / r["tau1"]) + r["amp2"] * np.exp(-(l - 2) / r["tau2"])
    np.testing.assert_allclose(ours, boundary_curve(l, **c), rtol=1e-9, atol=1e-9)


def test_boundary_curve_form():
    l = np.array([0.0, 1.0, 100.0])
    v = boundary_curve(l, 10.0, 4.0, 0.5, 3.0, 2.0)
    assert v[0] == pytest.approx(10.0)
    assert v[1] == pytest.approx(10 - 4 * (1 - np.exp(-2)) - 3 * (1 - np.exp(-0.5)))
    assert v[2] == pytest.approx(3.0, abs=1e-12)


def test_bad_grid_is_rejected():
    with pytest.raises(ValueError, match="rope step"):
        grid_axis(1.0, 5.0, 0.0, "rope")
    with pytest.raises(ValueError, match="maximum"):
        grid_axis(5.0, 1.0, 0.5, "rope")
