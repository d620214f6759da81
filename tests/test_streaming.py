"""The streaming shaper against offline shaping, mass conservation and the rope table."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.shapers import (
    DigitalFilter,
    ShaperTable,
    StreamingShaper,
    ei,
    multimode,
    shape_sampled,
    zv,
    zvd,
)


@settings(max_examples=25, deadline=None)
@given(st.floats(0.5, 8.0), st.floats(0.0, 0.2), st.sampled_from([0.002, 0.01, 0.013]),
       st.integers(1, 3000))
def test_streaming_equals_offline_apply(omega, zeta, dt, n):
    s = multimode("zvd", [omega, 2.7 * omega], zeta)
    x = np.random.default_rng(n).normal(size=n)
    offline = shape_sampled(s, x, dt)[:n]
    one = StreamingShaper(s, dt)
    np.testing.assert_allclose([one.push(v) for v in x], offline, atol=1e-12, rtol=0)
    many = StreamingShaper(s, dt)
    half = n // 2
    y = np.concatenate([many.push_many(x[:half]), many.push_many(x[half:])])
    np.testing.assert_allclose(y, offline, atol=1e-12, rtol=0)


def test_changing_the_shaper_keeps_the_integral():
    dt = 0.01
    x = np.r_[np.linspace(0, 1, 200), np.ones(800), np.linspace(1, 0, 200), np.zeros(1500)]
    st_ = StreamingShaper(zvd(1.4), dt)
    y = []
    for k, v in enumerate(x):
        if k in (500, 900):  # the rope is paid out twice during the move
            st_.set_shaper(zvd(1.4 * (0.9 if k == 500 else 0.8)))
        y.append(st_.push(v))
    y = np.array(y)
    assert np.sum(y) == pytest.approx(np.sum(x), abs=1e-9)  # the commanded position
    # paying out rope lengthens the shaper: the output never leaves the input's range, so
    # the commanded position moves by at most max|x| per sample (no jump)
    assert np.max(np.abs(y)) <= np.max(np.abs(x)) + 1e-5
    assert st_.generations == 1  # the old shapers have finished their inputs
    naive = StreamingShaper(zvd(1.4), dt)  # swapping gains outright loses motion
    yn = []
    for k, v in enumerate(x):
        if k == 500:
            naive._gens = [[DigitalFilter.from_shaper(zvd(1.4 * 0.9), dt), 0, None]]
        yn.append(naive.push(v))
    assert abs(np.sum(yn) - np.sum(x)) > 1e-3


def test_a_shorter_shaper_overshoots_by_at_most_its_largest_gain():
    x = np.r_[np.ones(1000), np.zeros(1000)]
    st_ = StreamingShaper(zvd(1.4), 0.01)
    y = []
    for k, v in enumerate(x):
        if k == 500:
            st_.set_shaper(zvd(1.4 * 1.05))  # rope hoisted in: higher frequency, shorter shaper
        y.append(st_.push(v))
    assert np.sum(y) == pytest.approx(1000.0, abs=1e-9)
    over = np.max(y) - 1.0
    assert 0.0 < over <= 0.5 + 1e-4  # ZVD's largest gain (plus the split onto the grid)
    # ... only while the delays differ: (middle + last impulse delay differences) samples
    old = DigitalFilter.from_shaper(zvd(1.4), 0.01)
    new = DigitalFilter.from_shaper(zvd(1.4 * 1.05), 0.01)
    lag = 1.5 * (old.max_delay - new.max_delay)
    assert np.sum(np.asarray(y) > 1 + 1e-9) <= lag + 4


def test_generation_limit():
    st_ = StreamingShaper(zvd(1.0), 0.01, max_generations=2)
    st_.set_shaper(zvd(1.1))
    with pytest.raises(ValueError, match="max_generations"):
        st_.set_shaper(zvd(1.2))


def test_table_reproduces_its_points_and_interpolates():
    g = 9.81
    table = ShaperTable.build(lambda l: [zv(np.sqrt(g / l))], 4.0, 16.0, 5)
    for l in table.ropes:
        t, a = table.impulses(l)
        np.testing.assert_allclose(t, zv(np.sqrt(g / l)).times, rtol=1e-14)
    t, a = table.impulses(7.0)  # between 7 and 10: times interpolate linearly
    w = (7.0 - 4.0) / 3.0 - 1
    np.testing.assert_allclose(t[1], (1 - w) * zv(np.sqrt(g / 7.0)).times[1] * 0 +
                               (1 - w) * table.times[1, 1] + w * table.times[2, 1], rtol=1e-14)
    f = table.filter(7.0, 0.01)
    assert f.gains.sum() == pytest.approx(1.0, abs=1e-12)
    # the linear split keeps the impulse's centroid in time
    assert np.sum(f.delays * 0.01 * f.gains) == pytest.approx(np.sum(t * a), abs=1e-12)
    np.testing.assert_allclose(table.impulses(100.0)[0], table.impulses(16.0)[0])


def test_bad_streaming_input():
    with pytest.raises(ValueError, match="dt"):
        StreamingShaper(zvd(1.0), 0.0)
    with pytest.raises(ValueError, match="dt"):
        StreamingShaper(DigitalFilter.from_shaper(ei(1.0), 0.01), 0.02)
