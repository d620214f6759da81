"""Shaper families, algebra and designs, each checked against an independent computation."""
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from antisway import SlenderPayloadCrane
from antisway.shapers import (
    FAMILIES,
    Shaper,
    box_frequency_bands,
    design,
    design_for_crane,
    discretize,
    ei,
    ei2,
    ei3,
    multimode,
    mzv,
    robust_box,
    shape_sampled,
    si,
    um_zv,
    worst_residual_over_box,
    zv,
    zvd,
    zvdd,
    zvddd,
)

omegas = st.floats(0.1, 50.0)
zetas = st.floats(0.0, 0.4999)
vtols = st.floats(0.01, 0.2)


def direct_residual(shaper, omega, zeta=0.0):
    """Residual vibration from the time-domain response of a damped oscillator.

    Superpose the impulse responses of x'' + 2 zeta w x' + w^2 x = sum A_i delta(t - t_i)
    and measure the amplitude of the free vibration after the last impulse, relative to
    a single unit impulse. Independent of the phasor formula in the library.
    """
    wd = omega * np.sqrt(1 - zeta**2)
    tn = shaper.times[-1]
    # x(t) for t >= tn is exp(-zeta w t)(C cos wd t + S sin wd t) / wd ...
    x = sum(a * np.exp(-zeta * omega * (tn - ti)) * np.sin(wd * (tn - ti)) / wd
            for a, ti in zip(shaper.amplitudes, shaper.times))
    v = sum(a * np.exp(-zeta * omega * (tn - ti))
            * (wd * np.cos(wd * (tn - ti)) - zeta * omega * np.sin(wd * (tn - ti))) / wd
            for a, ti in zip(shaper.amplitudes, shaper.times))
    # amplitude of the envelope exp(-zeta w s) R sin(wd s + phi) at s = 0 from (x, v)
    return np.sqrt(x**2 + ((v + zeta * omega * x) / wd) ** 2) * wd


# --- zero vibration families ----------------------------------------------------------

@pytest.mark.parametrize("family", [zv, zvd, zvdd, zvddd, mzv])
@given(omega=omegas, zeta=zetas)
def test_zero_residual_at_design_frequency(family, omega, zeta):
    s = family(omega, zeta)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.all(s.amplitudes > 0)
    assert s.residual_vibration(omega, zeta) < 1e-12
    assert direct_residual(s, omega, zeta) < 1e-12


@given(omega=omegas, zeta=zetas, ratio=st.floats(0.3, 3.0))
def test_phasor_formula_equals_time_domain_residual(omega, zeta, ratio):
    s = zvdd(omega, zeta)
    assert s.residual_vibration(ratio * omega, zeta) == pytest.approx(
        direct_residual(s, ratio * omega, zeta), rel=1e-9, abs=1e-12)


def test_zv_durations_are_multiples_of_half_the_damped_period():
    w, z = 2.0, 0.1
    td = 2 * np.pi / (w * np.sqrt(1 - z * z))
    for n, f in enumerate([zv, zvd, zvdd, zvddd], start=1):
        assert f(w, z).duration == pytest.approx(n * td / 2, rel=1e-14)
    assert mzv(w, z).duration == pytest.approx(0.75 * td)


def test_zvd_derivative_of_residual_vanishes_at_design():
    w = 3.0
    s = zvd(w)
    h = 1e-4
    slope = (s.residual_vibration(w + h) - s.residual_vibration(w - h)) / (2 * h)
    assert abs(slope) < 1e-6


@pytest.mark.parametrize("family, published, exact", [
    (zv, 0.06, lambda v: 4 * np.arcsin(v) / np.pi),
    (zvd, 0.29, lambda v: 4 * np.arcsin(np.sqrt(v)) / np.pi),
    (zvdd, 0.48, None),
    (ei, 0.40, None),
])
def test_insensitivity_at_5_percent_matches_published(family, published, exact):
    width = family(1.7).insensitivity(1.7, 0.05)
    assert width == pytest.approx(published, abs=0.006)
    if exact is not None:  # undamped ZV: V = |cos(pi r / 2)|, ZVD: V = cos^2(pi r / 2)
        assert width == pytest.approx(exact(0.05), rel=1e-8)


# --- extra-insensitive family ---------------------------------------------------------

def _band_between_outer_zeros(s, omega, zeta, n_zeros, n=40001):
    """Sensitivity curve and the indices of its ``n_zeros`` zeros nearest the design."""
    r = np.linspace(0.05, 3.0, n)
    v = s.residual_vibration(r * omega, zeta)
    interior = np.arange(1, n - 1)
    dips = interior[(v[1:-1] < v[:-2]) & (v[1:-1] <= v[2:]) & (v[1:-1] < 1e-3)]
    nearest = np.sort(dips[np.argsort(np.abs(np.log(r[dips])))[:n_zeros]])
    return r, v, nearest


@pytest.mark.parametrize("family, zeros, humps", [(ei, 2, 1), (ei2, 3, 2), (ei3, 4, 3)])
@given(vtol=vtols)
def test_undamped_ei_family_meets_its_defining_conditions(family, zeros, humps, vtol):
    s = family(2.0, 0.0, vtol)
    r, v, dips = _band_between_outer_zeros(s, 2.0, 0.0, zeros)
    assert dips.size == zeros
    inside = slice(dips[0], dips[-1] + 1)
    assert v[inside].max() == pytest.approx(vtol, rel=1e-6)  # every hump reaches vtol ...
    peaks = [i for i in range(dips[0] + 1, dips[-1]) if v[i] >= v[i - 1] and v[i] >= v[i + 1]]
    assert len(peaks) == humps
    np.testing.assert_allclose(v[peaks], vtol, rtol=1e-5)  # ... and no more
    np.testing.assert_allclose(s.amplitudes, s.amplitudes[::-1], atol=1e-15)  # symmetric


def test_undamped_closed_forms_are_the_limit_of_the_damped_solver():
    for family in (ei, ei2, ei3):
        exact = family(2.0, 0.0, 0.05)
        near = family(2.0, 1e-7, 0.05)
        np.testing.assert_allclose(near.amplitudes, exact.amplitudes, atol=1e-5)
        np.testing.assert_allclose(near.times, exact.times, atol=1e-5)


@given(omega=omegas, zeta=st.floats(0.0, 0.3), vtol=st.floats(0.05, 0.2))
def test_ei_residual_equals_vtol_at_design(omega, zeta, vtol):
    s = ei(omega, zeta, vtol)
    assert s.residual_vibration(omega, zeta) == pytest.approx(vtol, rel=1e-9)
    assert direct_residual(s, omega, zeta) == pytest.approx(vtol, rel=1e-8)


@pytest.mark.parametrize("family, max_zeta, zeros", [(ei, 0.3, 2), (ei2, 0.15, 3), (ei3, 0.1, 4)])
@given(omega=st.floats(0.2, 20.0), frac=st.floats(0.0, 1.0), vtol=st.floats(0.05, 0.2))
def test_damped_ei_family_stays_within_10_percent_of_vtol_in_band(family, max_zeta, zeros, omega,
                                                                  frac, vtol):
    zeta = frac * max_zeta
    s = family(omega, zeta, vtol)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    r, v, dips = _band_between_outer_zeros(s, omega, zeta, zeros)
    assert dips.size == zeros and r[dips[0]] < 1 < r[dips[-1]]
    inside = v[dips[0]:dips[-1] + 1]
    assert inside.max() <= 1.1 * vtol
    assert inside.max() >= 0.9 * vtol


@given(omega=omegas, zeta=st.floats(0.0, 0.49))
def test_um_zv_has_unity_magnitude_and_zero_residual(omega, zeta):
    s = um_zv(omega, zeta)
    np.testing.assert_allclose(np.abs(s.amplitudes), 1.0)
    assert s.amplitudes[1] < 0
    assert s.residual_vibration(omega, zeta) < 1e-10
    assert s.duration < zv(omega, zeta).duration


# --- algebra ----------------------------------------------------------------------------

@given(w1=omegas, w2=omegas, zeta=st.floats(0, 0.3), probe=st.floats(0.1, 60.0))
def test_residual_of_convolution_is_product_of_residuals(w1, w2, zeta, probe):
    a, b = zvd(w1, zeta), mzv(w2, zeta)
    c = a * b
    assert c.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    assert c.duration == pytest.approx(a.duration + b.duration)
    assert c.residual_vibration(probe, zeta) == pytest.approx(
        a.residual_vibration(probe, zeta) * b.residual_vibration(probe, zeta), rel=1e-9, abs=1e-12)


def test_convolution_merges_equal_times():
    s = zv(1.0) * zv(1.0)  # ZV*ZV is ZVD: impulses at 0, T/2, T
    assert len(s) == 3
    np.testing.assert_allclose(s.amplitudes, zvd(1.0).amplitudes, atol=1e-15)
    np.testing.assert_allclose(s.times, zvd(1.0).times, atol=1e-12)


def test_prune_drops_small_impulses_and_renormalises():
    s = Shaper(np.array([0, 1, 2, 3.0]), np.array([0.5, 0.0005, 0.4995, 0.0]))
    p = s.prune(1e-3)
    np.testing.assert_array_equal(p.times, [0, 2])
    assert p.amplitudes.sum() == pytest.approx(1.0)
    assert p.amplitudes[0] / p.amplitudes[1] == pytest.approx(0.5 / 0.4995)


def test_dual_zvd_cancels_both_modes():
    crane = SlenderPayloadCrane(3.0, 3.0)
    om = crane.natural_frequencies()
    full = multimode("zvd", om, 0.2, prune_tol=None)
    assert len(full) == 9
    assert np.max(full.residual_vibration(om, 0.2)) < 1e-12
    pruned = multimode("zvd", om, 0.2)
    assert np.all(np.abs(pruned.amplitudes) >= 1e-3)
    # dropping impulses below 1e-3 costs at most their total weight in residual
    dropped = 1 - np.sum(np.abs(full.amplitudes)[np.abs(full.amplitudes) >= 1e-3])
    assert np.max(pruned.residual_vibration(om, 0.2)) <= 2 * dropped + 1e-12


def test_registry_covers_every_family_and_rejects_unknown():
    assert set(FAMILIES) == {"zv", "zvd", "zvdd", "zvddd", "mzv", "ei", "ei2", "ei3", "um-zv",
                             "uniform-smoother", "triangle-smoother", "si", "robust"}
    crane = SlenderPayloadCrane(8.0, 3.0)
    for name, fam in FAMILIES.items():
        if fam.needs_box:  # no single-mode form: designed over a crane's box only
            with pytest.raises(ValueError, match="uncertainty box"):
                design(name, 2.0)
            s = design_for_crane(name, crane, 0.0, 0.05, 0.1)
            assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-9)
            # under vtol (plus the LP's margin) at every mode over the box
            assert worst_residual_over_box(s, crane, 0.1) <= 0.05 * 1.05
            continue
        s = design(name, 2.0, 0.05, 0.05)
        assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(ValueError, match="shaper family must be one of"):
        design("nope", 1.0)


def test_family_traits_decide_the_modes_a_crane_is_shaped_on():
    crane = SlenderPayloadCrane(8.0, 3.0)
    w = crane.natural_frequencies()
    for name, fam in FAMILIES.items():
        if fam.needs_box:
            continue
        s = design_for_crane(name, crane, 0.0, 0.05, prune_tol=None)
        want = w[:1] if fam.modes == "lowest" else w
        # the product of one single-mode design per shaped mode, nothing else
        ref = Shaper.unit()
        for omega in want:
            ref = ref * design(name, float(omega), 0.0, 0.05)
        np.testing.assert_allclose(s.times, ref.times, atol=1e-12)
        np.testing.assert_allclose(s.amplitudes, ref.amplitudes, atol=1e-12)
    assert FAMILIES["triangle-smoother"].modes == "lowest" and FAMILIES["zvd"].modes == "all"
    # correction factors scale the design frequencies, one per mode
    s = design_for_crane("zvd", crane, factors=[1.1, 0.9], prune_tol=None)
    np.testing.assert_allclose(sorted(w for w, _ in s.modes), sorted(w * [1.1, 0.9]), rtol=1e-12)
    with pytest.raises(ValueError, match="factors"):
        design_for_crane("zvd", crane, factors=[1.0])


# --- optimal designs ----------------------------------------------------------------------

@pytest.mark.parametrize("lo, hi, zeta", [(0.85, 1.15, 0.0), (0.7, 1.3, 0.0), (2.0, 3.0, 0.1)])
def test_si_meets_its_bound_on_a_finer_sampling(lo, hi, zeta):
    s = si(lo, hi, 0.05, zeta)
    assert np.all(s.amplitudes >= 0)
    fine = np.linspace(lo, hi, 20011)
    assert s.residual_vibration(fine, zeta).max() <= 0.05


def test_si_is_no_longer_than_an_ei_that_covers_the_same_band():
    s = si(0.85, 1.15, 0.05)
    e = ei(1.0, 0.0, 0.05)  # EI's 5 % band is about +-20 %
    assert e.residual_vibration(np.linspace(0.85, 1.15, 2001)).max() <= 0.05 + 1e-12
    assert s.duration <= e.duration * (1 + 1 / 100)


def test_robust_box_design_covers_a_fresh_sampling_and_is_shorter_than_dual_zvd():
    crane = SlenderPayloadCrane(10.0, 3.0)
    s = robust_box(crane, spread=0.1, vtol=0.05)
    rng = np.random.default_rng(7)
    f = rng.uniform(0.9, 1.1, (2, 3000))
    box = SlenderPayloadCrane(10.0 * f[0], 3.0 * f[1])
    assert s.residual_vibration(box.natural_frequencies().ravel()).max() <= 0.05
    corners = SlenderPayloadCrane(10.0 * np.array([0.9, 0.9, 1.1, 1.1]),
                                  3.0 * np.array([0.9, 1.1, 0.9, 1.1]))
    assert s.residual_vibration(corners.natural_frequencies().ravel()).max() <= 0.05
    dual = multimode("zvd", crane.natural_frequencies(), 0.0)
    assert worst_residual_over_box(dual, crane, 0.1) <= 0.05  # Dual-ZVD covers it too ...
    assert s.duration < dual.duration  # ... but takes longer


def _whole_programme_design(w, vtol, n_grid=160, n_dirs=16, margin=0.005, rel_tol=2e-3):
    """The shortest shaper by bisection on the whole programme at every trial duration (every
    frequency's every projection), built here from the formulation in the module's docstring."""
    from scipy.optimize import linprog

    v = vtol * (1 - margin)

    def solve(T):
        t = np.linspace(0.0, T, n_grid + 1)
        phis = np.arange(n_dirs) * 2 * np.pi / n_dirs
        A = np.cos(w[None, :, None] * t[None, None, :] - phis[:, None, None]).reshape(-1, t.size)
        c = np.zeros(t.size)
        c[-1] = -1.0
        r = linprog(c, A_ub=A, b_ub=np.full(A.shape[0], v * np.cos(np.pi / n_dirs)),
                    A_eq=np.ones((1, t.size)), b_eq=[1.0], bounds=(0, None), method="highs")
        return (r.x, t) if r.status == 0 else None

    lo, hi = 0.0, np.pi / w.max()
    best = solve(hi)
    while best is None:
        lo, hi = hi, hi * 1.5
        best = solve(hi)
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        got = solve(mid)
        if got is None:
            lo = mid
        else:
            hi, best = mid, got
    x, t = best
    keep = x > 1e-9
    return t[keep], x[keep] / x[keep].sum()


@pytest.mark.parametrize("rope, payload, spread", [(10.0, 3.0, 0.1), (4.0, 6.0, 0.2)])
def test_the_robust_design_is_the_one_the_whole_programme_gives(rope, payload, spread):
    # the design decides each trial duration on a subset of the frequencies (cutting planes);
    # the shaper must be the one bisecting on the whole programme gives
    crane = SlenderPayloadCrane(rope, payload)
    bands = box_frequency_bands(crane, spread)
    w = np.unique(np.concatenate([np.linspace(lo, hi, 64) for lo, hi in bands]))
    times, amps = _whole_programme_design(w, 0.05)
    s = robust_box(crane, spread=spread, vtol=0.05)
    np.testing.assert_array_equal(s.times, times)
    np.testing.assert_array_equal(s.amplitudes, amps)


# --- digital shaping ------------------------------------------------------------------------

@given(omega=st.floats(0.5, 20.0), zeta=st.floats(0.0, 0.3), dt=st.floats(0.001, 0.02))
def test_discretized_shaper_keeps_zero_residual_on_the_grid(omega, zeta, dt):
    s = zvd(omega, zeta)
    d = discretize(s, dt)
    k = d.times / dt
    np.testing.assert_allclose(k, np.rint(k), atol=1e-9)
    assert d.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(d.amplitudes > 0)
    assert d.residual_vibration(omega, zeta) < 1e-10
    # naive rounding to the nearest sample does not keep it
    rounded = Shaper.from_impulses(np.rint(s.times / dt) * dt, s.amplitudes)
    assert rounded.residual_vibration(omega, zeta) >= d.residual_vibration(omega, zeta)


def test_discretized_dual_mode_shaper_cancels_both_modes():
    om = SlenderPayloadCrane(3.0, 3.0).natural_frequencies()
    s = multimode("zvd", om, 0.0)
    d = discretize(s, 0.01)
    assert np.max(d.residual_vibration(om)) < 1e-10
    probe = np.linspace(0.5, 8, 200)
    assert np.max(np.abs(d.sensitivity(probe) - s.sensitivity(probe))) < 0.02


def test_apply_equals_direct_convolution_for_grid_aligned_impulses():
    dt = 0.01
    s = Shaper(np.array([0.0, 0.25, 0.5]), np.array([0.25, 0.5, 0.25]))
    x = np.random.default_rng(3).normal(size=300)
    h = np.zeros(51)
    h[[0, 25, 50]] = [0.25, 0.5, 0.25]
    np.testing.assert_allclose(shape_sampled(s, x, dt), np.convolve(x, h), atol=1e-14)


def test_apply_preserves_a_step_and_batches():
    s = zvd(2.3, 0.05)
    x = np.ones((2, 500))
    y = shape_sampled(s, x, 0.01)
    assert y.shape[0] == 2
    np.testing.assert_allclose(y[:, 300:500], 1.0, atol=1e-12)


# --- invalid input --------------------------------------------------------------------------

@pytest.mark.parametrize("call, match", [
    (lambda: zvd(0.0), "omega"),
    (lambda: zvd(-1.0), "omega"),
    (lambda: zvd(np.nan), "omega"),
    (lambda: zvd(1.0, -0.1), "zeta"),
    (lambda: zvd(1.0, 1.0), "zeta"),
    (lambda: ei(1.0, 0.0, 0.0), "vtol"),
    (lambda: ei(1.0, 0.0, 1.0), "vtol"),
    (lambda: ei3(1.0, 0.35), "zeta"),
    (lambda: si(1.2, 0.8), "band"),
    (lambda: si(1.0, 1.0), "band"),
    (lambda: zvd(1.0).insensitivity(1.0, vtol=1.5), "vtol"),
    (lambda: discretize(zvd(1.0), 0.0), "dt"),
    (lambda: Shaper(np.array([0.0, 1.0]), np.array([0.5, 0.6])), "sum to 1"),
])
def test_invalid_input_raises_naming_it(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_product_shapers_discretize_factor_by_factor_non_negative_and_exact():
    om = SlenderPayloadCrane(11.0, 3.0).natural_frequencies()
    s = multimode("zvd", om, 0.0, prune_tol=None)
    assert len(s.factors) == 2
    d = discretize(s, 0.01)
    assert np.all(d.amplitudes > 0)
    assert np.max(d.residual_vibration(om)) < 1e-10
    # a pruned product is no longer a product: the general split, exact but with signs
    heavy = multimode("zvd", om, 0.2, prune_tol=0.02)
    assert len(heavy) < 9 and heavy.factors == ()
    dh = discretize(heavy, 0.01)
    # each impulse keeps its phasor at every design mode (seen from a common time, t = 0);
    # the renormalisation to sum 1 scales them by 1 + O((w dt)^2)
    def phasor_at_zero(sh, w):
        return np.sum(sh.amplitudes * np.exp(w * (0.2 + 1j * np.sqrt(1 - 0.04)) * sh.times))

    for w in om:
        assert abs(phasor_at_zero(dh, w)) == pytest.approx(abs(phasor_at_zero(heavy, w)), rel=1e-3)
    assert np.any(dh.amplitudes < 0)
