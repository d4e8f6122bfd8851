"""Which inputs a replayed sample reads (quad_bag/replay.py, sample_stamps): those logged
before the command's stamp in log time, the stamp moved by the quickest delivery of any command,
so one late first command does not shift every sample onto the next inputs."""

import numpy as np

from quad_bag import replay

PERIOD = 0.01


def _series(times_s: np.ndarray, stamps_s: np.ndarray) -> tuple:
    return np.asarray(times_s), np.round(np.asarray(stamps_s) * 1e9).astype(np.int64), [None] * len(times_s)


def test_a_late_first_command_does_not_shift_the_samples():
    base = 1000.0
    k = np.arange(50)
    # Odometry every 10 ms, logged 0.4 ms after its stamp; the loop samples 3 ms after each.
    odom = _series(base + k * PERIOD + 0.0004, base + k * PERIOD)
    stamps = base + k * PERIOD + 0.003
    logged = stamps + 0.0002
    logged[0] += 0.008  # the first command reached the recorder 8 ms late
    alignment, samples = replay._samples(odom, _series(logged, stamps), PERIOD)
    assert alignment == 'sample_stamps'
    odom_index = [i for i, *_ in samples]
    # Sample k had odometry k (3 ms old), not k + 1 (logged 7.4 ms after it was sampled).
    assert odom_index == list(k)
    read_at = np.array([w for _, _, w, _ in samples])
    np.testing.assert_allclose(read_at - stamps, 0.0002, atol=1e-9)
