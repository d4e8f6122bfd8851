"""Long commands draw a progress bar on a terminal, and nothing when stderr is not one or with
--json (docs/cli.md)."""

from __future__ import annotations

import fcntl
import os
import pty
import struct
import subprocess
import termios

from conftest import ROOT, run_quad

MONTE_CARLO = ('montecarlo', '--runs', '20', '--duration', '4', '--chunk-runs', '5')
# Chunks that last several of the bar's half-second polls: beside four busy processes the bar of
# 4 s chunks of 5 runs once showed only counts at chunk ends (0, 15, ... of 20).
LONG_CHUNKS = ('montecarlo', '--runs', '20', '--duration', '30', '--chunk-runs', '5')


def _stderr_on_a_terminal(*args: str) -> str:
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack('HHHH', 40, 120, 0, 0))
    env = dict(os.environ, QUAD_SKIP_SETUP='1')
    proc = subprocess.Popen([str(ROOT / 'quad'), *args], stdout=subprocess.DEVNULL, stderr=follower, env=env)
    os.close(follower)
    out = b''
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # EIO: the command closed the terminal
            break
        if not chunk:
            break
        out += chunk
    os.close(leader)
    assert proc.wait(timeout=300) == 0
    return out.decode(errors='replace').replace('\r', '\n')


def test_a_monte_carlo_on_a_terminal_shows_runs_done_rate_and_time_left():
    lines = [line for line in _stderr_on_a_terminal(*LONG_CHUNKS).splitlines() if line.startswith('Monte Carlo:')]
    # tqdm shows the rate as runs/s, or as s/runs below one run a second (a busy machine).
    assert lines and '20/20 runs' in lines[-1] and ('runs/s' in lines[-1] or 's/runs' in lines[-1]), lines
    # It moves within a chunk's flight, not only when chunks end (chunks of 5 runs: 5, 10, 15).
    assert any(f'{n}/20 runs' in line for line in lines for n in range(1, 20) if n % 5), lines


def test_nothing_is_drawn_off_a_terminal_or_with_json():
    piped = run_quad(*MONTE_CARLO)
    assert piped.returncode == 0 and 'runs/s' not in piped.stderr and 's/runs' not in piped.stderr, piped.stderr
    as_json = _stderr_on_a_terminal(*MONTE_CARLO, '--json')
    assert 'runs/s' not in as_json and 's/runs' not in as_json, as_json
