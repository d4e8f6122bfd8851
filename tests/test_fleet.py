"""Several vehicles in one graph (./quad fly --vehicles N): namespaced cascades on one domain,
starting apart, one recorder for all, the bag read per vehicle."""

import json

import pytest
from conftest import flew_to_the_end, run_quad

from quad_bag import report
from quad_bag.store import iter_decoded, read_bag
from quad_lab.core.scenarios import get_scenario
from quad_runner.fleet import fly_fleet

pytestmark = pytest.mark.graph


def test_three_vehicles_fly_apart_and_record_into_one_bag(tmp_path):
    bag_dir = tmp_path / 'bag'
    f = fly_fleet(get_scenario('demo'), 'event', 6.0, 3, workdir=tmp_path / 'run', record=bag_dir)
    assert len(f.exit_codes) == 10 and set(f.exit_codes.values()) == {0}, f.failed_nodes()
    bag = read_bag(bag_dir)
    assert report.vehicles(bag) == ['/uav1', '/uav2', '/uav3']
    starts = {}
    for ns in f.namespaces:
        view = report.vehicle_view(bag, ns)
        att, plant = f.node_stats[ns]['attitude_controller'], f.node_stats[ns]['plant']
        # Scored from the plant's first integrated command, as the packet-loss campaign: ten
        # processes on a slow machine can match a plant's command reader after its position loop
        # heard the first command and started the reference (a 1 m height error once in CI).
        flown = report.flight(view, start_s=plant['started_at_s'])
        # What the trigger sent, and any failsafe command (a start on a busy machine may see one),
        # all in the bag: counted over the whole bag, not the scored window (the plant's first
        # command is stamped by its clock, the recorder logs it a little later).
        sent = att['sent'] + att['failsafe_sent']
        assert report.flight(view)['topics']['control']['count'] == sent, (ns, att)
        # Ten processes on wall time: a loaded machine makes the loops miss samples (measured and
        # reported, e.g. 27 % beside four busy processes on 2 cores) and tracking then degrades;
        # the bound holds for loops that kept their samples.
        if att['loop']['missed_share'] <= 0.05:
            assert flown['tracking']['rms_m'] < 0.1, (ns, flown['tracking'], plant['started_at_s'])
        # Vehicle k starts, and its reference (held at its t = 0 sample until the first command)
        # begins, 2 m x (k - 1) along x from the first: compare the first of each, not means
        # (the vehicles start at different instants, so their circles run at different phases).
        first_odom = next(m for _, m in iter_decoded(view, f'{ns}/odom')).pose.pose.position.x
        first_ref = next(m for _, m in iter_decoded(view, f'{ns}/reference')).points[0].transforms[0].translation.x
        starts[ns] = (first_odom, first_ref)
        assert flew_to_the_end(f.node_stats[ns]['plant']), f.node_stats[ns]['plant']
    for k, ns in enumerate(f.namespaces):
        assert starts[ns][0] - starts['/uav1'][0] == pytest.approx(2.0 * k, abs=0.03)  # odometry noise 5 mm
        # The recorder can match a vehicle's reference after its first message (counted as missed;
        # docs/bags.md): then the first in the bag is a later sample (seen: /uav1's first 36, 2.9 um on).
        assert starts[ns][1] - starts['/uav1'][1] == pytest.approx(2.0 * k, abs=1e-3)
    out = run_quad('bag', 'traffic', str(bag_dir), '--vehicle', '/uav2', '--json')
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)['control']['topic'] == '/uav2/control'
    missing = run_quad('bag', 'traffic', str(bag_dir), '--vehicle', '/uav9')
    assert missing.returncode == 2 and 'vehicles: /uav1, /uav2, /uav3' in missing.stderr


def test_fly_refuses_a_fleet_it_cannot_fly():
    for args, needle in (
        (['--vehicles', '0'], 'at least 1'),
        (['--vehicles', '2', '--sync'], 'excludes --sync'),
        (['--vehicles', '2', '--scenario', 'paper003'], 'simulated time'),
    ):
        out = run_quad('fly', *args, '--duration', '1')
        assert out.returncode == 2 and needle in out.stderr, (args, out.stderr)
