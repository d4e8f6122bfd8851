"""The recorder's disk fills up mid-flight (docs/reliability.md, disk full): a tmpfs of 256 KiB
holds the bag. One clear error line, writing stops, the flight goes on, the bag up to its last
chunk on disk is repairable, and the recorder exits 1 at the end. Mounting the tmpfs needs
root: without it the test is skipped with one line (a failure under QUAD_TEST_REQUIRE_SYSTEM=1,
as CI sets it); as root, a tmpfs that cannot be mounted fails it."""

import os
import shutil
import subprocess

import pytest
from conftest import longest_stamp_gap, needs_from_the_machine

from quad_bag.store import read_bag, repair
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly


@pytest.fixture
def small_disk(tmp_path):
    mount = tmp_path / 'small'
    mount.mkdir()
    if os.geteuid() != 0:
        needs_from_the_machine('root to mount a 256 KiB tmpfs')
    out = subprocess.run(
        ['mount', '-t', 'tmpfs', '-o', 'size=256k', 'tmpfs', str(mount)], capture_output=True, text=True
    )
    if out.returncode != 0:
        pytest.fail(f'cannot mount a 256 KiB tmpfs for the disk-full test (needs root): {out.stderr.strip()}')
    try:
        yield mount
    finally:
        subprocess.run(['umount', str(mount)], check=True)


@pytest.mark.graph
def test_a_full_disk_stops_the_recording_in_one_line_and_the_flight_goes_on(tmp_path, small_disk):
    bag = small_disk / 'bag'
    f = fly(get_scenario('demo'), 'periodic', 12.0, workdir=tmp_path / 'run', record=bag)
    log = (tmp_path / 'run' / 'recorder.log').read_text()
    errors = [line for line in log.splitlines() if line.startswith('[ERROR]')]
    assert f.exit_codes['recorder'] == 1, (f.exit_codes, log[-2000:])
    assert len([e for e in errors if 'cannot write' in e]) == 1 and 'Traceback' not in log, errors
    assert 'No space left on device' in errors[0]
    assert f.exit_codes['plant'] == 0 and f.exit_codes['attitude_controller'] == 0, f.exit_codes
    assert f.node_stats['plant']['crashed'] is None and f.report['tracking']['rms_m'] < 0.05
    assert not (bag / 'metadata.yaml').exists()
    # Repair beside a copy (the small disk has no room for the finished copy).
    copy = tmp_path / 'bag'
    shutil.copytree(bag, copy)
    control = read_bag(repair(copy), allow_incomplete=False).of('/control')
    # How much of the flight fits depends on how long the plant's odometry ran alone before the
    # controllers came up (a CI run on 128 KiB kept 66 commands); a few tenths of a second is
    # enough to show the chunks on disk come back.
    assert len(control) > 20, len(control)
    assert longest_stamp_gap(control) < 0.2  # a prefix: no chunk missing inside
    assert len(control) < f.node_stats['attitude_controller']['sent']
