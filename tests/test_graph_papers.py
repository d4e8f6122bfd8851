"""The paper scenarios over the ROS graph. Their loops run at 1 kHz, so the graph flies on
simulated time at the scenario's real-time factor (0.25): 4 simulated seconds each, about 25 s of
wall time. Paper 003's event-triggered attitude loop sends only at events, so the saving is real
``control`` traffic; papers 000 and 001 fly periodic and must match their headless runs."""

import math

import pytest

from quad_bringup.core.lockstep import simulate
from quad_bringup.core.scenarios import get_scenario
from quad_bringup.graph import fly
from quad_core import metrics

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def _flown_on_simulated_time(f, samples: int) -> dict:
    """Common checks of a 1 kHz graph flight; returns the attitude loop's counters."""
    r = f.report
    assert set(f.exit_codes.values()) == {0}
    assert r['clock'] == 'simulated' and r['rtf'] == pytest.approx(0.25, abs=0.05)
    sender = f.node_stats['attitude_controller']
    assert sender['samples'] > 0.85 * samples, sender
    assert r['control']['received_total'] == sender['sent']
    # One sample per clock instant: a late timer on simulated time does not sample twice.
    assert r['control']['min_inter_event_s'] >= 0.001 - 1e-6, r['control']
    return sender


def test_paper001_graph_flight_matches_headless(tmp_path):
    s = get_scenario('paper001')
    f = fly(s, 'periodic', 4.0, workdir=tmp_path, rtf=s.graph_rtf)
    sender = _flown_on_simulated_time(f, 4000)
    assert sender['sent'] == sender['samples']
    # The monitor sees noisy odometry (0.01 m per axis); the headless run is scored on the truth.
    # Bound as tests/test_graph.py: within 0.012 m or 40 % of the headless RMS with that noise.
    headless = simulate(s, duration_s=4.0).report()['tracking']['rms_m']
    seen = math.sqrt(headless**2 + sum(v * v for v in s.noise['position_std']))
    graph = f.report['tracking']['rms_m']
    assert abs(graph - seen) < max(0.012, 0.4 * seen), (graph, seen)


def test_paper000_graph_flight_matches_headless(tmp_path):
    s = get_scenario('paper000')
    f = fly(s, 'periodic', 4.0, workdir=tmp_path, rtf=s.graph_rtf)
    _flown_on_simulated_time(f, 4000)
    # Paper 000 tracks z, roll, pitch and yaw (x and y drift by design); no sensor noise, so graph
    # and headless differ only by scheduling. Its errors are the 6 m climb's transient, so the
    # headless run is scored over the graph's window: the window opens when the monitor hears
    # every topic, which on one CI run was 2 s into the flight (flight_started_before_window_s).
    # Within 15 % on z and on the pitch and yaw errors (measured 1.762 vs 1.757 m, 0.0890 vs
    # 0.0885 rad with the window at the start).
    g = f.report
    offset = g['timings']['flight_started_before_window_s']
    h = simulate(s, duration_s=offset + 4.0)
    window = h.t >= offset - 1e-9
    tracking = metrics.tracking_metrics(h.t[window], h.position[window, 0], h.reference[window], s.transient_s)
    attitude = metrics.attitude_metrics(h.t[window], h.euler[window, 0], h.setpoint[window, 0, :3])
    assert g['tracking']['rms_xyz_m'][2] == pytest.approx(tracking['rms_xyz_m'][2], rel=0.15), offset
    for k in (1, 2):
        assert g['attitude']['rms_rad'][k] == pytest.approx(attitude['rms_rad'][k], rel=0.15), offset


def test_paper003_event_flight_sends_a_fraction_of_the_samples(tmp_path):
    s = get_scenario('paper003')
    f = fly(s, 'event', 4.0, workdir=tmp_path, rtf=s.graph_rtf)
    r = f.report
    sender = _flown_on_simulated_time(f, 4000)
    # The attitude loop sampled at 1 kHz of simulated time and transmitted a quarter or less; the
    # headless run sends 755 of 10,001 over 10 s, most in the take-off transient.
    assert sender['sent'] < 0.35 * sender['samples'], sender
    # After the take-off transient the position errors are the paper's (< 3 cm).
    assert max(r['tracking']['steady_state_xyz_m']) < 0.03
