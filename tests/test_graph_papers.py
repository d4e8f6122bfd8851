"""Paper 003 over the ROS graph (ISSUE 4): its event-triggered attitude loop sends only at events,
so the saving is real ``control`` traffic. 1 kHz loops, so the graph runs on simulated time at
the scenario's real-time factor (0.25): 4 simulated seconds, about 30 s of wall time."""
import pytest

from quad_bringup.core.scenarios import get_scenario
from quad_bringup.graph import fly


def test_paper003_event_flight_sends_a_fraction_of_the_samples(tmp_path):
    s = get_scenario('paper003')
    f = fly(s, 'event', 4.0, workdir=tmp_path, rtf=s.graph_rtf)
    r = f.report
    assert set(f.exit_codes.values()) == {0}
    assert r['clock'] == 'simulated' and r['rtf'] == pytest.approx(0.25, abs=0.05)
    sender = f.node_stats['attitude_controller']
    # The attitude loop sampled at 1 kHz of simulated time and transmitted a quarter or less; the
    # headless run sends 755 of 10,001 over 10 s, most in the take-off transient.
    assert sender['samples'] > 3500
    assert sender['sent'] < 0.35 * sender['samples'], sender
    assert r['control']['received_total'] == sender['sent']
    # After the take-off transient the position errors are the paper's (< 3 cm).
    assert max(r['tracking']['steady_state_xyz_m']) < 0.03
