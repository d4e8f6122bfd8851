"""Metrics on synthetic signals whose RMS, ISE, IADU and settling time are known by hand."""

import numpy as np
import pytest

from quad_core import metrics


def test_rms_max_and_ise_of_a_constant_offset():
    t = np.linspace(0.0, 2.0, 201)
    ref = np.zeros((201, 3))
    pos = np.tile([0.3, -0.4, 0.0], (201, 1))
    m = metrics.tracking_metrics(t, pos, ref, transient_s=1.0)
    assert m['rms_m'] == pytest.approx(0.5)
    assert m['max_m'] == pytest.approx(0.5)
    assert m['rms_xyz_m'] == pytest.approx([0.3, 0.4, 0.0])
    assert m['ise_xyz'] == pytest.approx([0.09 * 2.0, 0.16 * 2.0, 0.0])
    assert m['steady_state_window_s'] == pytest.approx([1.0, 2.0])


def test_ise_of_a_sine_is_half_its_square_amplitude_times_time():
    t = np.linspace(0.0, 10.0, 100001)
    err = 0.2 * np.sin(2 * np.pi * t)
    pos = np.c_[err, np.zeros_like(t), np.zeros_like(t)]
    m = metrics.tracking_metrics(t, pos, np.zeros_like(pos), transient_s=0.0)
    assert m['ise_xyz'][0] == pytest.approx(0.5 * 0.04 * 10.0, rel=1e-6)
    assert m['rms_xyz_m'][0] == pytest.approx(0.2 / np.sqrt(2), rel=1e-4)


def test_settling_time_of_an_exponential():
    t = np.linspace(0.0, 5.0, 5001)
    err = np.exp(-2.0 * t)
    # |e| <= 0.05 from t = ln(20) / 2 = 1.498 s on; sampled at 1 ms the next sample counts.
    (ts,) = metrics.settling_time(t, err, 0.05)
    assert ts == pytest.approx(np.log(20) / 2, abs=1e-3)
    assert metrics.settling_time(t, np.ones_like(t), 0.05) == [None]
    assert metrics.settling_time(t, np.zeros_like(t), 0.05) == [0.0]


def test_iadu_sums_absolute_increments():
    u = np.array([[0.0, 1.0], [2.0, 1.0], [1.0, 4.0], [1.0, 0.0]])
    assert metrics.iadu(u) == [3.0, 7.0]
    assert metrics.iadu(u[:1]) == [0.0, 0.0]


def test_attitude_error_wraps_across_pi():
    t = np.array([0.0, 1.0])
    euler = np.array([[0.0, 0.0, np.pi - 0.01], [0.0, 0.0, np.pi - 0.01]])
    sp = np.array([[0.0, 0.0, -np.pi + 0.01], [0.0, 0.0, -np.pi + 0.01]])
    m = metrics.attitude_metrics(t, euler, sp)
    assert m['rms_rad'][2] == pytest.approx(0.02)


def test_transmission_metrics_and_reduction():
    m = metrics.transmission_metrics(np.array([0.3, 0.0, 0.1]), heartbeats=1, events=2)
    assert m['sent'] == 3 and m['min_inter_event_s'] == pytest.approx(0.1)
    assert m['max_inter_event_s'] == pytest.approx(0.2)
    assert metrics.transmission_metrics(np.array([]))['min_inter_event_s'] is None
    assert metrics.reduction_pct(400, 30) == pytest.approx(92.5)
    assert metrics.reduction_pct(0, 0) == 0.0
    assert metrics.reduction_pct(1, 0) == 100.0  # one periodic message is still a baseline


def test_tracking_metrics_of_a_series_that_starts_late_with_distinct_axes():
    # 5 samples from t = 10 s; per axis a different error, so the axis of every reduction shows.
    t = 10.0 + np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    err = np.array([[0.5, 0.0, -0.2], [0.2, 0.1, -0.2], [0.01, -0.3, -0.2], [0.0, 0.02, -0.2], [0.0, 0.0, -0.2]])
    m = metrics.tracking_metrics(t, err + [1.0, 2.0, 3.0], np.tile([1.0, 2.0, 3.0], (5, 1)), transient_s=1.0)
    assert set(m) == {
        'rms_m', 'max_m', 'rms_xyz_m', 'max_xyz_m', 'steady_state_xyz_m', 'steady_state_window_s',
        'ise_xyz', 'settling_band_m', 'settling_time_xyz_s', 'samples',
    }  # fmt: skip
    assert m['max_xyz_m'] == pytest.approx([0.5, 0.3, 0.2])
    # Steady state from 1 s after the first sample: the last three samples.
    assert m['steady_state_xyz_m'] == pytest.approx([0.01 / 3, 0.32 / 3, 0.2])
    assert m['steady_state_window_s'] == pytest.approx([1.0, 2.0])
    # Settling into +-0.05 m: x after the sample at 0.5 s, y after 1.0 s, z never (0.2 m off).
    assert m['settling_band_m'] == 0.05 and m['settling_time_xyz_s'] == [1.0, 1.5, None]
    assert m['samples'] == 5
    # Trapezoids by hand for x: 0.5 * 0.5 * (0.25 + 0.04 + 0.04 + 0.0001 + 0.0001 + 0 + 0 + 0).
    assert m['ise_xyz'][0] == pytest.approx(0.25 * (0.29 + 0.0401 + 0.0001))


def test_settling_counts_the_last_excursion_and_the_band_edge():
    t = np.array([3.0, 4.0, 5.0, 6.0, 7.0])
    # Out, in, out again, then in: settled after the second excursion, at 6 s - 3 s.
    assert metrics.settling_time(t, np.array([0.2, 0.0, 0.2, 0.0, 0.0]), 0.05) == [3.0]
    # Exactly on the band is inside it.
    assert metrics.settling_time(t, np.array([0.2, 0.05, 0.05, 0.05, 0.05]), 0.05) == [1.0]


def test_two_samples_are_enough_for_an_integral_and_an_iadu():
    t, e = np.array([0.0, 2.0]), np.array([[1.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    m = metrics.tracking_metrics(t, e, np.zeros_like(e), transient_s=0.0)
    assert m['ise_xyz'][0] == pytest.approx(0.5 * 2.0 * (1.0 + 9.0))
    assert metrics.iadu(np.array([[1.0, 2.0], [4.0, 0.0]])) == [3.0, 2.0]
    a = metrics.attitude_metrics(t, np.array([[0.1, 0.0, 0.0], [0.3, 0.0, 0.0]]), np.zeros((2, 3)))
    assert set(a) == {'rms_rad', 'max_rad', 'ise_rpy'}
    assert a['max_rad'] == pytest.approx([0.3, 0.0, 0.0]) and a['ise_rpy'][0] == pytest.approx(0.1)
