"""Bag fuzzing (docs/reliability.md): a small bag cut at every chunk boundary and at random byte
offsets, and with random bit flips. Every reader (./quad bag info, traffic, compare, plot,
export, repair, and the player) answers within a time bound with its result or one clear line;
never a traceback or a hang. What repair gives back is the bag's messages in order with none
altered: from a cut file, a prefix of them."""

from __future__ import annotations

import contextlib
import io
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from quad_bag.store import BagWriter, read_bag
from quad_lab.cli import main as quad_main
from quad_runner.graph import domain_lease, executable, graph_env

BOUND_S = 30.0  # per reader call; a clean read of this bag takes well under a second
SEED = 13
READERS = ('info', 'traffic', 'compare', 'plot', 'export', 'repair')


class Hung(BaseException):
    """Raised by the alarm; a BaseException, so no reader's error handling can swallow it."""


def _source(folder: Path) -> Path:
    """Two seconds of flight from the shipped event-mode demo bag, in chunks of 16 KiB (about ten)."""
    demo = read_bag(ROOT / 'bags' / 'demo' / 'event')
    start = demo.of('/control')[0].log_ns
    w = BagWriter(folder, chunk_size=16384)
    for t in demo.topics.values():
        w.add_topic(t.name, t.type, [])
    for m in demo.messages:
        if 0 <= m.log_ns - start < 2_000_000_000:
            w.write(m.topic, m.data, m.log_ns, m.publish_ns)
    w.close()
    return folder


def _chunk_boundaries(mcap_path: Path) -> list[int]:
    from mcap.reader import make_reader

    with open(mcap_path, 'rb') as fh:
        summary = make_reader(fh).get_summary()
    edges = {c.chunk_start_offset for c in summary.chunk_indexes}
    edges |= {c.chunk_start_offset + c.chunk_length for c in summary.chunk_indexes}
    return sorted(edges)


def _cases(root: Path, source: Path) -> dict[str, tuple[Path, bool]]:
    """name -> (damaged bag folder, whether it is a cut: repair must then give a prefix)."""
    data = (source / f'{source.name}_0.mcap').read_bytes()
    rng = np.random.default_rng(SEED)
    damaged: dict[str, tuple[bytes, bool]] = {}
    for offset in _chunk_boundaries(source / f'{source.name}_0.mcap'):
        damaged[f'cut-at-chunk-edge-{offset}'] = (data[:offset], True)
    for offset in rng.integers(8, len(data), 6):
        damaged[f'cut-at-{offset}'] = (data[:offset], True)
    for flips in (1,) * 10 + (32,) * 3:
        blob = bytearray(data)
        positions = rng.integers(0, len(data), flips)
        for p in positions:
            blob[p] ^= 1 << int(rng.integers(0, 8))
        damaged[f'{flips}-bit-flips-first-at-{positions[0]}'] = (bytes(blob), False)
    cases = {}
    for name, (blob, cut) in damaged.items():
        folder = root / name
        folder.mkdir()
        (folder / f'{name}_0.mcap').write_bytes(blob)
        meta = (source / 'metadata.yaml').read_text().replace(f'{source.name}_0.mcap', f'{name}_0.mcap')
        (folder / 'metadata.yaml').write_text(meta)
        cases[name] = (folder, cut)
    return cases


@pytest.fixture(scope='module')
def fuzzed(tmp_path_factory):
    root = tmp_path_factory.mktemp('fuzz')
    source = _source(root / 'source')
    return source, _cases(root, source)


def _on_alarm(_signum, _frame):
    raise Hung()


def _run(args: list[str]) -> tuple[int, str, str, float]:
    """./quad ARGS in this process (hundreds of calls, so no interpreter start each), bounded."""
    import time

    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, BOUND_S)
    t0 = time.monotonic()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = quad_main(args)
    except Hung:
        pytest.fail(f'./quad {" ".join(args)} did not answer within {BOUND_S:g} s')
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    return code, out.getvalue(), err.getvalue(), time.monotonic() - t0


def _reader_args(reader: str, bag: Path, source: Path, scratch: Path) -> list[str]:
    if reader == 'compare':
        return ['bag', 'compare', str(source), str(bag)]
    if reader in ('plot', 'export'):
        return ['bag', reader, str(bag), '--out', str(scratch / reader)]
    return ['bag', reader, str(bag)]


def _messages(bag) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.log_ns, m.data) for m in bag.messages]


def _is_ordered_subsequence(part: list, whole: list) -> bool:
    it = iter(whole)
    return all(any(x == y for y in it) for x in part)


def test_every_reader_answers_each_damaged_bag_in_time_with_its_result_or_one_line(fuzzed, tmp_path):
    source, cases = fuzzed
    original = _messages(read_bag(source))
    assert len(cases) > 25 and len(original) > 400
    outcomes = {'ok': 0, 'refused': 0}
    for name, (bag, cut) in cases.items():
        for reader in READERS:
            scratch = tmp_path / name
            scratch.mkdir(exist_ok=True)
            code, _out, err, _ = _run(_reader_args(reader, bag, source, scratch))
            what = f'{reader} {name}: {err}'
            assert 'Traceback' not in err, what
            lines = [line for line in err.splitlines() if line.strip()]
            if code == 0:
                outcomes['ok'] += 1
            else:
                outcomes['refused'] += 1
                assert len(lines) == 1 and lines[0].startswith('quad: '), what
            if reader == 'repair' and code == 0:
                repaired = bag.with_name(bag.name + '_repaired')
                got = _messages(read_bag(repaired, allow_incomplete=False))
                if cut:
                    assert got == original[: len(got)], name
                else:
                    assert _is_ordered_subsequence(got, original), name
                shutil.rmtree(repaired)
    # Both answers occur: damage the readers tolerate, and damage they refuse.
    print('fuzz outcomes', outcomes)
    assert outcomes['ok'] > 0 and outcomes['refused'] > 0, outcomes


@pytest.mark.graph
def test_the_player_answers_damaged_bags_in_one_line(fuzzed):
    _, cases = fuzzed
    names = sorted(cases)
    picked = [n for n in names if n.startswith('cut-at-chunk')][1:2] + [n for n in names if 'flips' in n][:2]
    for name in picked:
        bag, _ = cases[name]
        with domain_lease() as dom:
            out = subprocess.run(
                [executable('quad_bag', 'player'), '--ros-args', '-p', f'bag:={bag}']
                + ['-p', 'rate:=20.0', '-p', 'wait_timeout_s:=0.0'],
                env=graph_env(dom),
                capture_output=True,
                text=True,
                timeout=BOUND_S + 30,
            )
        assert 'Traceback' not in out.stderr + out.stdout, name
        if out.returncode != 0:
            assert len([x for x in out.stderr.splitlines() if x.strip()]) == 1, (name, out.stderr)
