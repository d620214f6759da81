"""Applicability boundary on small grids, checked against direct computation."""
import numpy as np
import pytest
import scipy.linalg

from antisway.boundary import boundary_curve, fit_boundary, grid_axis, sweep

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
