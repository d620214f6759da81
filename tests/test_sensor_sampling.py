"""The sensors as a reusable object: what reaches a controller, sample by sample."""
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.control.sensor_sampling import SensorSampler
from antisway.control.sensors import Sensors, SwaySensor

DT = 0.01


@settings(max_examples=40, deadline=None)
@given(period=st.integers(1, 20), latency=st.integers(0, 30), lanes=st.integers(1, 4))
def test_each_frame_arrives_one_latency_after_its_capture(period, latency, lanes):
    sampler = SensorSampler(Sensors(SwaySensor(noise=0.0, period=period * DT, latency=latency * DT)),
                            DT, lanes)
    arrivals = []
    for k in range(200):
        sampler.encoders(k, np.zeros(lanes), np.full(lanes, 10.0))
        got = sampler.frame(k, np.full(lanes, float(k)))  # the reading is the sample's index
        if got is not None:
            values, age = got
            assert age == latency and np.all(values == k - latency)
            arrivals.append(k)
    expected = [c + latency for c in range(0, 200, period) if c + latency < 200]
    assert arrivals == expected


def test_noise_resolution_and_dropouts_have_the_stated_statistics():
    sway = SwaySensor(noise=0.02, quantum=0.005, period=DT, latency=0.0, dropout=0.25)
    sampler = SensorSampler(Sensors(sway, trolley_noise=0.003), DT, lanes=8, seed=11)
    frames, trolley = [], []
    for k in range(5000):
        x, rope = sampler.encoders(k, np.full(8, 2.0), np.full(8, 7.0))
        trolley.append(x)
        assert np.all(rope == 7.0)
        frames.append(sampler.frame(k, np.full(8, 0.1))[0])
    frames, trolley = np.array(frames), np.array(trolley)
    lost = np.isnan(frames)
    n = lost.size
    # binomial: the lost fraction within 4 standard deviations of 0.25
    assert abs(lost.mean() - 0.25) < 4 * math.sqrt(0.25 * 0.75 / n)
    kept = frames[~lost]
    assert np.allclose(kept / 0.005, np.round(kept / 0.005))  # on the resolution's grid
    assert abs(kept.std() - math.sqrt(0.02 ** 2 + 0.005 ** 2 / 12)) < 0.001
    assert abs(trolley.std() - 0.003) < 1e-4 and abs(trolley.mean() - 2.0) < 1e-4


def test_an_outage_loses_every_frame_captured_in_it():
    sampler = SensorSampler(Sensors(SwaySensor(noise=0.0, period=0.1, latency=0.05)), DT, 2,
                            outages=[(1.0, 2.0)])
    got = {}
    for k in range(400):
        sampler.encoders(k, np.zeros(2), np.ones(2))
        f = sampler.frame(k, np.ones(2))
        if f is not None:
            got[k - f[1]] = f[0]
    for capture, values in got.items():
        assert np.all(np.isnan(values)) == (1.0 <= capture * DT < 2.0)


def test_without_a_sway_sensor_no_frame_arrives():
    sampler = SensorSampler(Sensors(None), DT)
    assert all(sampler.frame(k, None) is None for k in range(50))
    assert not sampler.is_capture(0)


def test_one_camera_frame_is_lost_whole_on_both_coordinates():
    sensors = Sensors(SwaySensor(noise=0.001, latency=0.0, dropout=0.5))
    for one_frame in (True, False):
        s = SensorSampler(sensors, 0.01, 2, seed=3, one_frame=one_frame)
        lost = []
        for k in range(3000):
            s.encoders(k, [0.0, 0.0], [10.0, 10.0])
            got = s.frame(k, [0.01, -0.01])
            if got is not None:
                lost.append(tuple(np.isnan(got[0])))
        kinds = set(lost)
        assert (True, True) in kinds and (False, False) in kinds
        mixed = {(True, False), (False, True)} & kinds
        # one frame: both or neither (300 frames, half lost); per lane: mixed ones appear
        assert (not mixed) if one_frame else bool(mixed)


@settings(max_examples=60, deadline=None)
@given(noise=st.sampled_from([0.0, 1e-3, 0.02]), quantum=st.sampled_from([0.0, 1e-3, 0.01]),
       rope_quantum=st.sampled_from([0.0, 0.005]), seed=st.integers(0, 2 ** 16),
       x=st.floats(-50.0, 50.0), rope=st.floats(0.5, 40.0))
def test_one_lanes_encoders_are_the_batch_ones_and_draw_alike(noise, quantum, rope_quantum,
                                                              seed, x, rope):
    sensors = Sensors(SwaySensor(noise=0.01, period=0.1, latency=0.05), trolley_noise=noise,
                      trolley_quantum=quantum, rope_quantum=rope_quantum)
    batch = SensorSampler(sensors, DT, 1, np.random.default_rng(seed))
    one = SensorSampler(sensors, DT, 1, np.random.default_rng(seed))
    for k in range(30):
        m_x, m_l = batch.encoders(k, [x + 0.01 * k], [rope])
        got = one.encoders_one(k, x + 0.01 * k, rope)
        assert np.array_equal([m_x[0], m_l[0]], got)  # to the bit, the sign of a zero too
        assert np.signbit(m_x[0]) == np.signbit(got[0])
        a, b = batch.frame(k, [0.1]), one.frame(k, [0.1])  # the draws after stay in step
        assert (a is None) == (b is None) and (a is None or np.array_equal(a[0], b[0]))


@settings(max_examples=200, deadline=None)
@given(prev=st.floats(-1.0, 1.0), req=st.one_of(st.floats(-5.0, 5.0), st.just(math.nan),
                                                st.just(math.inf), st.just(-0.0)),
       a_max=st.floats(0.01, 3.0), v_max=st.floats(0.1, 4.0))
def test_the_closed_loops_one_lane_ramp_is_the_drives(prev, req, a_max, v_max):
    from antisway.control.drive import Drive
    from antisway.control.runtime_simulation import _ramp

    drive = Drive(v_max, a_max, 0.2)
    prev = max(-v_max, min(v_max, prev))
    want = drive.ramp(prev, req, DT)
    got = _ramp(drive, prev, req, DT)
    assert isinstance(got, float) and got == want and np.signbit(got) == np.signbit(want)


@settings(max_examples=300, deadline=None)
@given(value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(-0.0),
                       st.floats(-1.0, 1.0), st.just(1e308)),
       quantum=st.one_of(st.just(0.0), st.floats(1e-9, 1.0)))
def test_one_floats_quantisation_is_numpys_to_the_bit(value, quantum):
    from antisway.control.sensors import quantise, quantise_one

    with np.errstate(over="ignore", invalid="ignore"):  # the reference may overflow; the float one says nothing
        want = float(quantise(value, quantum))
    got = quantise_one(value, quantum)
    assert (math.isnan(want) and math.isnan(got)) or (got == want and
                                                      math.copysign(1.0, got) == math.copysign(1.0, want))
