"""ros2 param set on a flying cascade (docs/parameters.md, "Live parameters"): thresholds and the
mode change the traffic from the next sample, invalid values are refused with the start's
one-line reason and change nothing, structural parameters are read-only."""

import math

import numpy as np
import pytest

from quad_bag import report
from quad_bag.flight_report import TRANSMISSIONS_TOPIC
from quad_bag.store import iter_decoded, read_bag
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly

pytestmark = pytest.mark.graph

HEARTBEAT_S = get_scenario('demo').trigger_params['max_silence_s']
REFUSED = [
    ({'mode': 'bogus'}, "mode='bogus' is not one of periodic, event"),
    ({'controller': 'pd'}, 'read-only'),
    ({'rate_hz': 50.0}, 'read-only'),
    ({'lowpass.min_inter_event_s': 0.6}, f'max_silence_s ({HEARTBEAT_S:g}) is below min_inter_event_s (0.6)'),
    ({'lowpass.margin_thrust': -1.0}, 'margin_thrust'),
    ({'lowpass.margin_thrust': math.nan}, 'margin_thrust'),
    # The heartbeat rule holds live as at start: a heartbeat the plant would not wait for, or a
    # plant timeout the heartbeat would not fit in, is refused (the plant's timeout is 1 s).
    ({'lowpass.max_silence_s': 1.5}, 'max_silence_s = 1.5 s) is not shorter than the plant command_timeout_s (1 s)'),
    ({'plant_command_timeout_s': HEARTBEAT_S / 2}, 'is not shorter than the plant command_timeout_s'),
    # One bad value refuses the whole request: the good margin must not be taken either.
    ({'lowpass.margin_thrust': 3.0, 'mode': 'bogus'}, 'bogus'),
]


def _refuse_all(view):
    out = []
    for values, _ in REFUSED:
        out.append([(r.successful, r.reason) for r in view.client.set('attitude_controller', values)])
    return out


def _tighten(view):
    # A fifteenth of the demo's margins: headless, 50 sends/s instead of 5.0 over a 10 s flight
    # (a tenth gave 31, and 19.5 over the graph beside four busy processes).
    demo = get_scenario('demo').trigger_params
    tight = {'lowpass.margin_thrust': demo['margin_thrust'] / 15, 'lowpass.margin_torque': demo['margin_torque'] / 15}
    results = view.client.set('attitude_controller', tight)
    return view.now(), [r.successful for r in results]


def _periodic(view):
    return view.now(), [r.successful for r in view.client.set('attitude_controller', {'mode': 'periodic'})]


def test_param_set_changes_thresholds_and_mode_mid_flight_and_refuses_bad_values(tmp_path):
    """On synchronous time: what a set changes is counted in the commands' own stamps, with no
    sample lost to a busy machine."""
    bag_dir = tmp_path / 'bag'
    f = fly(
        get_scenario('demo'),
        'event',
        10.0,
        workdir=tmp_path / 'run',
        record=bag_dir,
        sync=True,
        actions=[(1.0, _refuse_all), (3.0, _tighten), (6.5, _periodic)],
    )
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    (_, refused), (_, (t_tight, tight_ok)), (_, (t_periodic, periodic_ok)) = f.actions
    for (values, needle), results in zip(REFUSED, refused):
        assert not any(ok for ok, _ in results), (values, results)
        reasons = ' '.join(reason for _, reason in results)
        assert needle in reasons and '\n' not in reasons, (values, reasons)
    assert tight_ok == [True] and periodic_ok == [True]

    stamps = _control_stamps(bag_dir)

    def rate(lo: float, hi: float) -> float:
        return float(np.sum((stamps >= lo) & (stamps < hi)) / (hi - lo))

    bag = read_bag(bag_dir)
    modes = report.traffic(bag)['control']['modes']
    assert [m['mode'] for m in modes] == ['event', 'periodic'], modes
    # The node announces the mode when it takes the set, with the samples it had taken. Every
    # instant is sampled on synchronous time, so the next sample is at the first one's stamp
    # plus that many periods: from it on, every sample sends. The runner's clock only follows
    # the plant's (it was 0.02 s behind in one CI run), so the set's instant is the node's count.
    period = 1.0 / get_scenario('demo').inner_rate_hz
    announced = [
        {kv.key: kv.value for kv in msg.values}
        for _, msg in iter_decoded(bag, report.find_topic(bag, TRANSMISSIONS_TOPIC))
    ]
    at_switch = next(int(a['samples']) for a in announced if a.get('mode') == 'periodic')
    first_periodic = stamps[0] + at_switch * period
    assert first_periodic >= 6.5 - period, (first_periodic, t_periodic)
    tail = stamps[stamps >= first_periodic - 1e-6]
    expected = first_periodic + period * np.arange(len(tail))
    assert tail[0] == pytest.approx(first_periodic, abs=1e-6) and np.allclose(tail, expected, atol=1e-6), tail[:5]
    assert len(tail) > 10 and tail[-1] > 10.0 - period - 1e-6, (first_periodic, tail[-1])
    # Headless: 5.0 sends/s before, 50 after the tightening.
    before, tight = rate(t_tight - 2.0, t_tight), rate(t_tight + 0.5, first_periodic)
    assert tight > 4.0 * before, (before, tight)
    assert f.node_stats['attitude_controller']['mode'] == 'periodic'
    assert f.report['tracking']['rms_m'] < 0.1


def _event(view):
    return view.now(), [r.successful for r in view.client.set('attitude_controller', {'mode': 'event'})]


def _control_stamps(bag_dir) -> np.ndarray:
    from conftest import command_stamps

    bag = read_bag(bag_dir)
    return np.array(command_stamps(list(bag.of(report.find_topic(bag, 'control')))))


def test_a_flight_switched_from_periodic_to_event_sends_what_a_flight_started_in_event_sends(tmp_path):
    """The shipped periodic file names the scenario's tuned trigger, so a live switch flies it, not
    the trigger's defaults (on synchronous time: both flights are the same flight up to the
    switch's instant)."""
    demo = get_scenario('demo')
    started = fly(demo, 'event', 10.0, workdir=tmp_path / 'a', record=tmp_path / 'event', sync=True)
    switched = fly(
        demo, 'periodic', 10.0, workdir=tmp_path / 'b', record=tmp_path / 'switched', sync=True, actions=[(3.0, _event)]
    )
    assert set(started.exit_codes.values()) == set(switched.exit_codes.values()) == {0}
    ((_, (_, ok)),) = switched.actions
    assert ok == [True]
    modes = report.traffic(read_bag(tmp_path / 'switched'))['control']['modes']
    assert [m['mode'] for m in modes] == ['periodic', 'event'], modes
    # From a second after the switch (the trigger's filter settled) to the end.
    t_from = modes[1]['from_s'] + 1.0
    event, after = _control_stamps(tmp_path / 'event'), _control_stamps(tmp_path / 'switched')
    n_event, n_after = int(np.sum(event >= t_from)), int(np.sum(after >= t_from))
    # Each heartbeat's phase follows the last send before the switch: the counts differ by at most
    # as many heartbeats as the window holds. The trigger's defaults (relative) sent 11 times as
    # many (308 against 28 over the last 6 s, measured), so a switch that lost the tuned point fails.
    heartbeats = int(np.ceil((10.0 - t_from) / HEARTBEAT_S))
    assert n_event > 10 and abs(n_after - n_event) <= heartbeats, (n_event, n_after, heartbeats)
    assert n_after < 3 * n_event
