"""Two minutes of the demo cascade with the recorder (docs/reliability.md, soak): every
process's resident memory flat after the first minute, and every command and setpoint the
senders counted in the bag (the 10-minute and 1-hour soaks: bench/soak.py)."""

import pytest

from quad_bringup.soak import RSS_GROWTH_LIMIT_B, fly_soak


@pytest.mark.graph
@pytest.mark.slow
def test_two_minutes_of_periodic_flight_keep_memory_flat_and_lose_no_message(tmp_path):
    soak = fly_soak('periodic', 120.0, tmp_path)
    growth = soak.growth_after_warm_up()
    assert set(growth) == {'recorder', 'plant', 'attitude_controller', 'position_controller'}, soak.rss.keys()
    assert all(g < RSS_GROWTH_LIMIT_B for g in growth.values()), soak.summary()
    assert all(code == 0 for code in soak.exit_codes.values()), soak.exit_codes
    for topic in ('/control', '/attitude_setpoint'):
        assert soak.counts[topic]['bag'] == soak.counts[topic]['sent'] > 0, soak.counts
    # The plant publishes idle odometry before the recorder may have matched it; what the bag
    # misses is no more than that (none once the vehicle flies).
    assert 0 <= soak.counts['/odom']['sent'] - soak.counts['/odom']['bag'] <= soak.odom_idle, soak.summary()
