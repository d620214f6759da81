"""Data-driven correction of the analytic model (the paper's Sec. 3, Figs. 6-7).

For a crane released by a unit impulse of trolley acceleration, the analytic model is
the modal sum ``theta_i(t) = sum_k C_ik sin(omega_k t)`` (see
:meth:`SlenderPayloadCrane.impulse_modal_coefficients`). The corrected model scales each
mode's frequency and shifts its phase, then maps the payload angle affinely:

    theta_i(t)   = sum_k C_ik sin(a_k omega_k t + phi_k)
    theta3raw(t) = payload_angle(theta_1(t), theta_2(t))
    theta3corr(t) = b0 + b1 theta3raw(t) + b2 t

and the seven parameters are fitted to a reference theta3 (by default the nonlinear
simulation of the same impulse) by bounded least squares over 3000 samples at 0.01 s.

Naming. Modes are numbered from the lowest here. The paper calls the *higher* mode 1,
so its ``a1, phi1`` belong to our high mode and ``a2, phi2`` to our low mode; results are
reported with the paper's names (``a1`` = high-mode factor).

Fitting. A frequency factor is a badly multimodal parameter over a 30 s record (a 5 %
error in a 5 rad/s mode is 7 rad of phase at the end), so the fit grows the window:
5, 15 then 30 s, each fit starting from the last. The fit is a Levenberg-Marquardt with
the bounds enforced by projection. By default it is compiled and runs one configuration
per thread, summing ``J^T J`` sample by sample (``engine="compiled"``,
:mod:`.correction_kernel`); ``engine="batched"`` runs the same iteration on arrays of
every configuration at once; ``engine="scipy"`` runs ``scipy.optimize.least_squares``
(trust-region reflective, same residuals, Jacobian, bounds and windows) per
configuration, as the reference implementation both are tested against. The engines
agree to rounding in the directions the data determine; a parameter along a flat
direction of the fit may move within its standard error.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .._validate import count, positive
from ..executors import chunks, run_all
from ..motion import AccelCommand
from ..plants import Crane, build_plant
from ..simulation.simulate import simulate

__all__ = ["PARAMS", "PAPER_NAMES", "IDENTITY", "LOWER", "UPPER", "WINDOWS", "sample_times",
           "corrected_theta3", "nonlinear_impulse_reference", "standard_errors",
           "standard_errors_from_normal", "Calibration",
           "ENGINES", "calibrate"]

#: Parameter order inside this module: low-mode then high-mode factors and phases.
PARAMS = ("a_low", "a_high", "phi_low", "phi_high", "b0", "b1", "b2")
#: The paper's names for the same parameters.
PAPER_NAMES = {"a_low": "a2", "a_high": "a1", "phi_low": "phi2", "phi_high": "phi1",
               "b0": "b0", "b1": "b1", "b2": "b2"}
IDENTITY = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0])
#: Bounds: a in [0.5, 1.5], phi in [-pi, pi] rad, b0 in [-0.1, 0.1] rad, b1 in [0, 2],
#: b2 in [-0.01, 0.01] rad/s. They contain the paper's published means.
LOWER = np.array([0.5, 0.5, -np.pi, -np.pi, -0.1, 0.0, -0.01])
UPPER = np.array([1.5, 1.5, np.pi, np.pi, 0.1, 2.0, 0.01])
WINDOWS = (5.0, 15.0, 30.0)


def sample_times(n: int = 3000, dt: float = 0.01) -> np.ndarray:
    """The paper's fitting grid, ``k dt`` for k = 0..n-1 (0 to 29.99 s by default).

    Parameters
    ----------
    n : int
        Samples, in [2, 10^7].
    dt : float
        s, > 0.

    Returns
    -------
    ndarray, shape (n,)
        s.
    """

    return positive("dt", dt, allow_array=False) * np.arange(count("n", n, 2, 10**7))


def corrected_theta3(crane: Crane, params, t) -> np.ndarray:
    """The corrected analytic payload angle theta3corr for given correction parameters.

    Parameters
    ----------
    crane : SlenderPayloadCrane
        Batch shape ``batch``.
    params : array_like, shape batch + (7,)
        In the order ``PARAMS``: a_low, a_high, phi_low (rad), phi_high (rad), b0 (rad),
        b1, b2 (rad/s).
    t : array_like, shape (n_time,)
        s.

    Returns
    -------
    ndarray, shape batch + (n_time,)
        rad.
    """
    theta3, _ = _model(crane, np.asarray(params, float), np.asarray(t, float), jacobian=False)
    return theta3


_BLOCK = 64  # samples per block of the phasor recurrence (both engines)
# the Levenberg-Marquardt's stopping rule (both engines)
_LM_ITERATIONS = 30
_LM_GAIN_TOL = 1e-8


def _phasors(rate, phase, t):
    """exp(i (rate t + phase)) for rates/phases (N, 2) on times t, shape (N, 2, T).

    On a uniform grid the phasor is built from exact values at block starts times a
    short table of in-block rotations (complex products, no drift), which costs far
    less than a sine and a cosine per sample.
    """
    dt = t[1] - t[0] if t.size > 1 else 0.0
    block = _BLOCK
    if t.size < 2 or not _uniform(t):
        return np.exp(1j * (rate[..., None] * t + phase[..., None]))
    n_blocks = -(-t.size // block)
    starts = t[0] + dt * block * np.arange(n_blocks)
    head = np.exp(1j * (rate[..., None] * starts + phase[..., None]))  # (N, 2, Q)
    inner = np.exp(1j * rate[..., None] * (dt * np.arange(block)))  # (N, 2, B)
    full = (head[..., :, None] * inner[..., None, :]).reshape(rate.shape + (n_blocks * block,))
    return full[..., :t.size]


def _model(crane, p, t, jacobian=True, modal=None):
    """theta3corr (N, T) and optionally its Jacobian (N, T, 7) for a flat batch.

    ``modal``: the crane's (frequencies, impulse modal coefficients) when already known
    (they do not change while the parameters are fitted)."""
    om, C = modal if modal is not None else (crane.natural_frequencies(),  # (N, 2)
                                             crane.impulse_modal_coefficients())  # (N, 2, 2)
    a, phi = p[:, 0:2], p[:, 2:4]
    b0, b1, b2 = p[:, 4:5], p[:, 5:6], p[:, 6:7]
    z = _phasors(a * om, phi, t)  # exp(i psi_k), (N, 2 modes, T)
    s = z.imag
    th1 = C[:, 0, 0, None] * s[:, 0] + C[:, 0, 1, None] * s[:, 1]
    th2 = C[:, 1, 0, None] * s[:, 0] + C[:, 1, 1, None] * s[:, 1]
    if not jacobian:
        raw = crane.payload_angle(th1, th2)
        return b0 + b1 * raw + b2 * t, None
    raw, (g1, g2) = crane.payload_angle(th1, th2, gradient=True)
    out = b0 + b1 * raw + b2 * t
    c = z.real
    J = np.empty(out.shape + (7,))
    for k in range(2):
        dphi = b1 * (g1 * C[:, 0, k, None] + g2 * C[:, 1, k, None]) * c[:, k]
        J[..., 2 + k] = dphi
        J[..., k] = dphi * om[:, k, None] * t
    J[..., 4] = 1.0
    J[..., 5] = raw
    J[..., 6] = t
    return out, J


def nonlinear_impulse_reference(crane: Crane, t) -> np.ndarray:
    """The reference payload angle: the nonlinear model released by the same unit impulse.

    Parameters
    ----------
    crane : SlenderPayloadCrane
    t : array_like, shape (n_time,)
        s.

    Returns
    -------
    ndarray, shape batch + (n_time,)
        theta3, rad.
    """

    dt = float(t[1] - t[0])
    _, B = crane.linear_system()
    r = simulate(crane, AccelCommand.zero(), float(t[-1]), dt=dt, initial_state=B)
    return r.theta3[..., :t.size]


def _lm_batched(crane, ref, t, p0, iterations=_LM_ITERATIONS, gain_tol=_LM_GAIN_TOL):
    """Projected Levenberg-Marquardt, all configurations at once. Returns p (N, 7).

    A configuration drops out of the active set once an accepted step improves its cost
    by less than ``gain_tol`` (relative) or its damping passes 1e8 (no step helps).
    """
    p = p0.copy()
    active = np.arange(p.shape[0])
    lam = np.full(p.shape[0], 1e-3)
    om_all, C_all = crane.natural_frequencies(), crane.impulse_modal_coefficients()
    model, J = _model(crane, p, t, modal=(om_all, C_all))
    r = model - ref
    cost = np.einsum("nt,nt->n", r, r)
    eye = np.eye(7)
    for _ in range(iterations):
        if active.size == 0:
            break
        Ja, ra = J, r
        Jt = Ja.transpose(0, 2, 1)
        A = Jt @ Ja  # batched BLAS
        g = (Jt @ ra[..., None])[..., 0]
        diag = np.einsum("nii->ni", A)
        M = A + lam[active, None, None] * (diag[:, :, None] * eye + 1e-12 * eye)
        step = -np.linalg.solve(M, g[..., None])[..., 0]
        trial = np.clip(p[active] + step, LOWER, UPPER)
        sub = crane.take(active)
        m_new, J_new = _model(sub, trial, t, modal=(om_all[active], C_all[active]))
        r_new = m_new - ref[active]
        cost_new = np.einsum("nt,nt->n", r_new, r_new)
        better = cost_new < cost[active]
        gain = np.where(better, (cost[active] - cost_new) / np.maximum(cost[active], 1e-300), 0.0)
        p[active[better]] = trial[better]
        cost[active[better]] = cost_new[better]
        lam[active] = np.where(better, np.maximum(lam[active] / 3, 1e-12),
                               np.minimum(lam[active] * 4, 1e12))
        Ja[better] = J_new[better]
        ra[better] = r_new[better]
        J, r = Ja, ra
        keep = ~((better & (gain < gain_tol)) | (lam[active] > 1e8))
        active, J, r = active[keep], J[keep], r[keep]
    return p


def _uniform(t) -> bool:
    """Whether ``t`` is a uniform grid the block phasor recurrence applies to."""
    dt = t[1] - t[0]
    return bool(t.size > 2 * _BLOCK and np.allclose(np.diff(t), dt, rtol=0, atol=1e-12))


def _fit_compiled(crane, ref, t, windows, iterations=_LM_ITERATIONS, gain_tol=_LM_GAIN_TOL):
    """The compiled fit from the identity over every window: (params, RMSE before, RMSE
    after, standard errors), as :func:`_fit_chunk` returns them."""
    from .correction_kernel import lm_fit  # numba: compiled only when first used

    counts = np.array([np.count_nonzero(t <= w + 1e-9) for w in windows], dtype=np.int64)
    if np.any(counts < 2):
        raise ValueError(f"every fit window must hold at least 2 samples (windows {windows} s)")
    p0 = np.tile(IDENTITY, (crane.shape[0], 1))
    p, before, after, normal = lm_fit(
        crane.natural_frequencies(), np.ascontiguousarray(crane.impulse_modal_coefficients()),
        np.ascontiguousarray(crane.payload_arms()), np.ascontiguousarray(ref), t, p0, counts,
        np.array([_uniform(t[:m]) for m in counts]), _uniform(t), _BLOCK, iterations, gain_tol,
        LOWER, UPPER)
    return (p, np.sqrt(before / t.size), np.sqrt(after / t.size),
            standard_errors_from_normal(normal, after, t.size))


def _scipy_fit(crane_one, ref, t, p0):
    def fun(p):
        return _model(crane_one, p[None], t)[0][0] - ref

    def jac(p):
        return _model(crane_one, p[None], t)[1][0]

    p0 = np.clip(p0, LOWER + 1e-12, UPPER - 1e-12)
    return least_squares(fun, p0, jac=jac, bounds=(LOWER, UPPER), method="trf",
                         xtol=1e-12, ftol=1e-14, gtol=1e-14, max_nfev=400).x


@dataclass(frozen=True, eq=False)
class Calibration:
    """Fitted correction parameters per configuration.

    Parameters
    ----------
    rope, payload : ndarray, shape (n,)
        m.
    params : ndarray, shape (n, 7)
        In the order ``PARAMS``.
    rmse_before, rmse_after : ndarray, shape (n,)
        RMS error of the analytic model against the reference before and after, rad.
    std_errors : ndarray, shape (n, 7)
        Standard error of each parameter (units of ``params``): the square root of the
        diagonal of ``s^2 (J^T J)^-1`` at the solution over the whole record, with ``s^2``
        the residual sum of squares over (samples - 7). The residual is model error, not
        noise, so this measures how well the record determines a parameter rather than a
        confidence interval; a parameter along a flat direction of the fit has a large one.
    """

    rope: np.ndarray  # (N,) m
    payload: np.ndarray  # (N,) m
    params: np.ndarray  # (N, 7) in PARAMS order
    rmse_before: np.ndarray  # (N,) rad: identity parameters (the raw analytic model)
    rmse_after: np.ndarray  # (N,) rad
    std_errors: np.ndarray  # (N, 7) in PARAMS order

    @property
    def improvement_pct(self) -> np.ndarray:
        return 100.0 * (1.0 - self.rmse_after / self.rmse_before)

    def mean(self, name: str) -> float:
        """Mean of a parameter by either naming (ours or the paper's)."""
        ours = {v: k for k, v in PAPER_NAMES.items()}.get(name, name)
        return float(np.mean(self.params[:, PARAMS.index(ours)]))

    def summary(self) -> dict:
        """Means of every parameter (paper's names) and the mean RMSE improvement, %."""
        out = {PAPER_NAMES[k]: float(np.mean(self.params[:, i])) for i, k in enumerate(PARAMS)}
        out["rmse_improvement_pct"] = float(np.mean(self.improvement_pct))
        out["configurations"] = int(self.rope.size)
        out["rmse_before_mean_deg"] = float(np.degrees(np.mean(self.rmse_before)))
        out["rmse_after_mean_deg"] = float(np.degrees(np.mean(self.rmse_after)))
        return out

    def frequency_factors(self) -> tuple[float, float]:
        """Mean (low-mode, high-mode) frequency factors for Corrected-Dual-ZVD."""
        return self.mean("a_low"), self.mean("a_high")


def standard_errors(J: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Standard errors of least-squares parameters from the Jacobian and residuals.

    Parameters
    ----------
    J : ndarray, shape (n, n_time, p)
        Jacobian of the residuals at the solution.
    r : ndarray, shape (n, n_time)
        Residuals at the solution.

    Returns
    -------
    ndarray, shape (n, p)
        ``sqrt(diag(s^2 (J^T J)^-1))`` with ``s^2 = |r|^2 / (n_time - p)``; ``inf`` where
        ``J^T J`` is singular.
    """
    n_time = J.shape[-2]
    return standard_errors_from_normal(J.transpose(0, 2, 1) @ J, np.einsum("nt,nt->n", r, r),
                                       n_time)


def standard_errors_from_normal(A: np.ndarray, rss: np.ndarray, n_time: int) -> np.ndarray:
    """Standard errors from ``J^T J`` and the residual sum of squares.

    Parameters
    ----------
    A : ndarray, shape (n, p, p)
        ``J^T J`` at the solution.
    rss : ndarray, shape (n,)
        ``|r|^2`` at the solution.
    n_time : int
        Samples in the fit.

    Returns
    -------
    ndarray, shape (n, p)
        As :func:`standard_errors`.
    """
    p = A.shape[-1]
    s2 = rss / max(n_time - p, 1)
    out = np.full(A.shape[:2], np.inf)
    scale = np.sqrt(np.einsum("nii->ni", A))
    ok = np.all(scale > 0, axis=1)
    # the inverse of the correlation form is far better conditioned than that of J^T J
    R = A[ok] / (scale[ok, :, None] * scale[ok, None, :])
    cond = np.linalg.cond(R)
    good = cond < 1e14
    idx = np.flatnonzero(ok)[good]
    inv_diag = np.einsum("nii->ni", np.linalg.inv(R[good])) / scale[idx] ** 2
    out[idx] = np.sqrt(s2[idx, None] * inv_diag)
    return out


def _fit_chunk(task):
    """Fit one chunk of configurations: (params, RMSE before, RMSE after, std errors)."""
    rope, payload, ref, t, windows, engine = task
    crane = build_plant("slender", rope, length=payload)
    if engine == "compiled":
        return _fit_compiled(crane, ref, t, windows)
    p = np.tile(IDENTITY, (rope.size, 1))
    model0 = _model(crane, p, t, jacobian=False)[0]
    before = np.sqrt(np.mean((model0 - ref) ** 2, axis=-1))
    for w in windows:
        m = t <= w + 1e-9
        if engine == "batched":
            p = _lm_batched(crane, ref[:, m], t[m], p)
        else:
            p = np.array([_scipy_fit(crane.take([i]), ref[i, m], t[m], p[i])
                          for i in range(p.shape[0])])
    model, J = _model(crane, p, t)
    return (p, before, np.sqrt(np.mean((model - ref) ** 2, axis=-1)),
            standard_errors(J, model - ref))


ENGINES = ("compiled", "batched", "scipy")


def calibrate(rope, payload, reference=None, t=None, engine: str = "compiled",
              chunk: int = 16, windows=WINDOWS, progress=None, executor=None) -> Calibration:
    """Fit the seven correction parameters for every configuration.

    Parameters
    ----------
    rope, payload : array_like, shape (n,)
        Configurations, m.
    reference : None, callable or array_like, optional
        ``None`` for the nonlinear impulse response, a callable
        ``reference(crane, t) -> theta3 (n, n_time)``, or recorded theta3 ``(n, n_time)``.
    t : array_like, optional
        Sample times, s, strictly increasing (default :func:`sample_times`).
    engine : {"compiled", "batched", "scipy"}
        The compiled Levenberg-Marquardt, the same on arrays of every configuration, or
        scipy's ``least_squares`` per configuration.
    chunk : int
        Configurations fitted per batch.
    windows : sequence of float
        Growing fit windows, s.
    progress : callable, optional
        ``progress(done, total)``, in chunks.
    executor : Executor, optional
        Where the chunks run (:mod:`antisway.executors`); default this process.

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        Shapes that differ, bad lengths, times not increasing, an unknown engine or a
        reference of the wrong shape.
    """
    rope = np.atleast_1d(np.asarray(rope, float))
    payload = np.atleast_1d(np.asarray(payload, float))
    if rope.shape != payload.shape or rope.ndim != 1:
        raise ValueError("rope and payload must be 1-D arrays of equal length")
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)} (got {engine!r})")

    chunk = count("chunk", chunk, 1, 10**6)
    t = sample_times() if t is None else np.asarray(t, float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be at least 2 finite sample times, s, strictly increasing")
    N = rope.size
    params = np.empty((N, 7))
    before = np.empty(N)
    after = np.empty(N)
    errors = np.empty((N, 7))
    everything = build_plant("slender", rope, length=payload)
    if reference is None:
        reference_all = nonlinear_impulse_reference(everything, t)
    elif callable(reference):
        reference_all = np.asarray(reference(everything, t), float)
    else:
        reference_all = np.asarray(reference, float)
    if reference_all.shape != (N, t.size):
        raise ValueError(f"reference must have shape ({N}, {t.size}) (configurations x samples); "
                         f"got {reference_all.shape}")

    parts = chunks(N, chunk)
    tasks = [(rope[c.start:c.stop], payload[c.start:c.stop], reference_all[c.start:c.stop], t,
              tuple(windows), engine) for c in parts]
    for c, (p, b, a, e) in zip(parts, run_all(_fit_chunk, tasks, executor, progress)):
        params[c.start:c.stop], before[c.start:c.stop], after[c.start:c.stop] = p, b, a
        errors[c.start:c.stop] = e
    return Calibration(rope, payload, params, before, after, errors)
