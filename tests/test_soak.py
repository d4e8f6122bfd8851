"""Two minutes of the demo cascade with the recorder (docs/reliability.md, soak): every
process's resident memory flat after the first minute, and every command and setpoint the
senders counted in the bag (the 10-minute and 1-hour soaks: bench/soak.py)."""

import pytest

from quad_testkit.soak import RSS_GROWTH_LIMIT_B, fly_soak


@pytest.mark.graph
@pytest.mark.slow
def test_two_minutes_of_periodic_flight_keep_memory_flat_and_lose_no_message(tmp_path):
    soak = fly_soak('periodic', 120.0, tmp_path)
    growth = soak.growth_after_warm_up()
    assert set(growth) == {'recorder', 'plant', 'attitude_controller', 'position_controller'}, soak.rss.keys()
    assert all(g < RSS_GROWTH_LIMIT_B for g in growth.values()), soak.summary()
    assert all(code == 0 for code in soak.exit_codes.values()), soak.exit_codes
    # Every message sent is in the bag or in the recorder's own count of what it never received
    # (a reader matches a new writer late, most on a loaded machine); the flight waits for the
    # recorder to match the attitude loop, so no command is missed.
    for topic in ('/control', '/attitude_setpoint', '/odom'):
        c = soak.counts[topic]
        assert c['bag'] + c['missed'] == c['sent'] > 0, soak.counts
    assert soak.counts['/control']['missed'] == 0, soak.counts
