"""The data-driven correction: recovery of known parameters, engines, Jacobian."""
import numpy as np
import pytest

from antisway import SlenderPayloadCrane
from antisway.study.correction import (
    IDENTITY,
    PARAMS,
    _model,
    calibrate,
    corrected_theta3,
    nonlinear_impulse_reference,
    sample_times,
)

L = np.array([3.0, 10.0, 31.5, 6.0])
LP = np.array([3.0, 3.0, 19.0, 1.0])
# a1 = 1.05 (high mode), a2 = 0.97 (low), phi1 = -0.2, phi2 = 0.3, b0, b1 = 0.8, b2
TRUE = np.array([0.97, 1.05, 0.3, -0.2, 0.001, 0.8, -0.0002])


@pytest.mark.parametrize("engine", ["compiled", "batched", "scipy"])
def test_recovers_known_parameters_from_a_synthetic_reference(engine):
    crane = SlenderPayloadCrane(L, LP)
    t = sample_times()
    ref = corrected_theta3(crane, np.tile(TRUE, (L.size, 1)), t)
    cal = calibrate(L, LP, reference=ref, engine=engine)
    np.testing.assert_allclose(cal.params, np.tile(TRUE, (L.size, 1)), atol=1e-6)
    assert np.all(cal.rmse_after < 1e-10)
    assert cal.summary()["a1"] == pytest.approx(1.05, abs=1e-6)  # the paper's a1 is the high mode
    assert cal.summary()["phi2"] == pytest.approx(0.3, abs=1e-6)


def test_identity_parameters_give_the_analytic_model():
    crane = SlenderPayloadCrane(L, LP)
    t = sample_times()
    np.testing.assert_allclose(corrected_theta3(crane, np.tile(IDENTITY, (L.size, 1)), t),
                               crane.impulse_response(t).theta3, atol=1e-15)


def test_jacobian_matches_finite_differences():
    crane = SlenderPayloadCrane(L[:2], LP[:2])
    t = sample_times(500)
    p = np.tile(TRUE, (2, 1))
    _, J = _model(crane, p, t)
    for k in range(7):
        h = 1e-6 * max(1.0, abs(TRUE[k]))
        dp = np.zeros(7)
        dp[k] = h
        up = _model(crane, p + dp, t, jacobian=False)[0]
        dn = _model(crane, p - dp, t, jacobian=False)[0]
        np.testing.assert_allclose(J[..., k], (up - dn) / (2 * h), atol=1e-8,
                                   err_msg=PARAMS[k])


@pytest.mark.parametrize("engine", ["compiled", "batched"])
def test_lm_engines_agree_with_scipy_on_the_nonlinear_reference(engine):
    a = calibrate(L, LP, engine=engine)
    b = calibrate(L, LP, engine="scipy")
    np.testing.assert_allclose(a.rmse_after, b.rmse_after, rtol=1e-4)
    np.testing.assert_allclose(a.params[:, [0, 1, 5]], b.params[:, [0, 1, 5]], atol=1e-4)
    assert np.all(a.improvement_pct > 50)


def test_compiled_fit_runs_the_batched_iteration():
    """The same iteration summed sample by sample: the same RMSEs to rounding, and every
    parameter within a small fraction of its standard error; the standard errors and
    RMSEs from the summed J^T J equal those of the stored Jacobian."""
    t = sample_times()
    ref = nonlinear_impulse_reference(SlenderPayloadCrane(L, LP), t)
    a = calibrate(L, LP, reference=ref, engine="compiled")
    b = calibrate(L, LP, reference=ref, engine="batched")
    np.testing.assert_allclose(a.rmse_before, b.rmse_before, rtol=1e-12)
    np.testing.assert_allclose(a.rmse_after, b.rmse_after, rtol=1e-9)
    assert np.all(np.abs(a.params - b.params) <= 1e-3 * b.std_errors)
    np.testing.assert_allclose(a.std_errors, b.std_errors, rtol=1e-6)


def test_compiled_fit_on_a_grid_that_is_not_uniform():
    """Off a uniform grid the phasors are exact per sample; the fit still recovers."""
    t = np.sort(np.random.default_rng(3).uniform(0, 30, 2000))
    t[0] = 0.0
    crane = SlenderPayloadCrane(L[:2], LP[:2])
    ref = corrected_theta3(crane, np.tile(TRUE, (2, 1)), t)
    cal = calibrate(L[:2], LP[:2], reference=ref, t=t)
    np.testing.assert_allclose(cal.params, np.tile(TRUE, (2, 1)), atol=1e-6)


def test_times_and_engine_are_checked():
    with pytest.raises(ValueError, match="strictly increasing"):
        calibrate(L, LP, t=np.array([0.0, 0.02, 0.01]))
    with pytest.raises(ValueError, match="engine must be one of compiled, batched, scipy"):
        calibrate(L, LP, engine="fast")


def test_reference_can_be_a_callable_or_recorded_and_is_checked():
    t = sample_times()
    rec = nonlinear_impulse_reference(SlenderPayloadCrane(L, LP), t)
    a = calibrate(L, LP, reference=rec)
    b = calibrate(L, LP, reference=lambda crane, tt: nonlinear_impulse_reference(crane, tt))
    np.testing.assert_allclose(a.params, b.params)
    with pytest.raises(ValueError, match="reference must have shape"):
        calibrate(L, LP, reference=rec[:, :100])
