"""The graph: real processes, both modes, over real topics.

Bounds, and why:
- tracking RMS < 0.05 m: headless, the demo tracks to about 0.013 m; the graph adds 5 mm/axis of
  odometry noise to what the monitor sees (odom is the measured state) and 10-25 ms of loop
  latency, and a 2-core machine shared with three other processes adds jitter. 0.05 m is far
  below what a broken cascade does (it diverges, or falls: metres) yet leaves 3x margin.
- event-mode control count < 30 % of periodic (headless gives about 14 %; the bound leaves room for graph timing).
- headless vs graph agree: the graph's RMS is compared with the headless RMS combined with the
  odometry noise the monitor sees, sqrt(rms^2 + sum sigma^2), within 0.012 m or 40 %,
  whichever is larger (latency and scheduling jitter are not in the headless model); the
  event-mode control rates within 40 % of each other (the trigger sees different noise and
  timing).
"""

import json
import math

import numpy as np
import pytest

from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly

pytestmark = pytest.mark.graph

DURATION_S = 12.0


@pytest.fixture(scope='module')
def flights(tmp_path_factory):
    s = get_scenario('demo')
    out = {}
    for mode in ('periodic', 'event'):
        out[mode] = fly(s, mode, DURATION_S, workdir=tmp_path_factory.mktemp(mode))
    return out


@pytest.fixture(scope='module')
def headless():
    s = get_scenario('demo')
    return {mode: simulate(s, mode, duration_s=DURATION_S).report() for mode in ('periodic', 'event')}


def diagnosis(flight) -> str:
    """What a failing assertion shows: the report and the end of every node's log."""
    logs = '\n'.join(
        f'--- {p.name}\n' + '\n'.join(p.read_text(errors='replace').splitlines()[-15:])
        for p in sorted(flight.workdir.glob('*.log'))
    )
    return (
        json.dumps({k: flight.report[k] for k in ('exit_codes', 'rtf', 'topics', 'control', 'timings')}, default=str)
        + '\n'
        + logs
    )


@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_it_flies_and_every_process_exits_cleanly(flights, mode):
    f = flights[mode]
    why = diagnosis(f)
    assert f.exit_codes == {'attitude_controller': 0, 'position_controller': 0, 'plant': 0}, why
    r = f.report
    # The flight lasted DURATION_S: as many 100 Hz odometry messages arrived (counted, not set).
    assert r['topics']['odom']['count'] == pytest.approx(100 * DURATION_S, rel=0.1), why
    assert r['tracking']['rms_m'] < 0.05, why + json.dumps(r['tracking'])
    assert r['rtf'] == pytest.approx(1.0, abs=0.05), why
    assert r['topics']['odom']['rate_hz'] == pytest.approx(100.0, rel=0.2), why
    assert r['topics']['attitude_setpoint']['rate_hz'] == pytest.approx(50.0, rel=0.2), why


def test_periodic_sends_every_sample(flights):
    r = flights['periodic'].report
    loop = r['loops']['attitude_controller']
    # Every sample taken sends; the samples it took and those a busy machine made it miss are its
    # 100 Hz (an idle machine misses under 1 %, docs/results.md; this asserts the count, not the load).
    assert r['control']['sender_sent'] == loop['samples'], loop
    assert loop['samples'] + loop['missed'] == pytest.approx(100 * DURATION_S, rel=0.05), loop
    assert r['topics']['control']['rate_hz'] == pytest.approx(100.0 * (1 - loop['missed_share']), rel=0.1), loop
    assert r['control']['heartbeats'] == 0


def test_event_mode_saves_real_traffic(flights):
    p, e = flights['periodic'].report, flights['event'].report
    why = diagnosis(flights['event'])
    assert e['topics']['control']['count'] < 0.3 * p['topics']['control']['count'], why
    c = e['control']
    assert c['sent'] >= 1 and c['events'] >= 1
    # The monitor, another process, received (almost) every message the sender counted.
    assert 0.98 * c['sender_sent'] <= c['received_total'] <= c['sender_sent'], why
    # Sampling instants in the stamps: the minimum inter-event time holds up to timer jitter.
    bounds = get_scenario('demo').trigger_params
    assert c['min_inter_event_s'] >= bounds['min_inter_event_s'] - 0.008, why
    assert c['max_inter_event_s'] <= bounds['max_silence_s'] + 0.05, why


def test_headless_and_graph_agree(flights, headless):
    noise = get_scenario('demo').noise['position_std']
    seen_noise2 = float(np.sum(np.square(noise)))
    for mode in ('periodic', 'event'):
        g = flights[mode].report['tracking']['rms_m']
        h = math.sqrt(headless[mode]['tracking']['rms_m'] ** 2 + seen_noise2)
        assert abs(g - h) <= max(0.012, 0.4 * h), (mode, g, h)
    # Rates, not counts: the graph's window may open a little after its flight started.
    ge = flights['event'].report['topics']['control']['rate_hz']
    he = headless['event']['control']['sent'] / headless['event']['duration_s']
    assert abs(ge - he) <= 0.4 * he, (ge, he)


def test_the_plant_measured_the_loop_latency(flights):
    lat = flights['periodic'].report['latency_s']
    # Stamp to arrival: positive (causal) and under 50 ms at 100 Hz on this machine.
    assert lat['p50'] is not None and 0 < lat['p50'] < 0.05
    assert 0 < lat['p99'] < 0.5


@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_every_loop_reports_its_sampling_and_accounts_for_every_instant(flights, mode):
    """Missed samples are measured, never hidden: each loop's samples plus the instants it
    skipped span the time it ran. The loops run from their first sample (before the window
    opens) to SIGINT, so the span is at least the flight and at most the whole run."""
    r = flights[mode].report
    s = get_scenario('demo')
    run_s = r['timings']['connected_s'] + DURATION_S + r['timings']['stop_s'] + 2.0
    for name, rate in (('position_controller', s.outer_rate_hz), ('attitude_controller', s.inner_rate_hz)):
        loop = r['loops'][name]
        assert loop is not None, diagnosis(flights[mode])
        instants = loop['samples'] + loop['missed']
        assert DURATION_S * rate - 2 <= instants <= run_s * rate, (name, loop, r['timings'])
        assert loop['missed_share'] == pytest.approx(loop['missed'] / instants)
        assert loop['jitter_p50_s'] is not None and loop['jitter_p99_s'] is not None
    attitude, control = r['loops']['attitude_controller'], r['control']
    assert attitude['samples'] >= control['sender_sent']
    # In periodic mode every sample is sent and stamped when it was taken. A sample late by less
    # than a period still takes its instant of the timer's grid, so two stamps up to two periods
    # apart can skip none; a gap of two periods or more has a whole instant in it that no sample
    # took on time: missed, or caught up late, and the loop must have counted it.
    if mode == 'periodic' and control['max_inter_event_s'] >= 2.0 / s.inner_rate_hz + 1e-6:
        assert attitude['missed'] + attitude['late'] >= 1, (attitude, control)
