"""Memory a bag writer keeps per chunk until close(): the MCAP writer's chunk index objects
against the writer's compacted ones (docs/reliability.md, soak), in the same run.

    ./quad python bench/bag_index_memory.py [--chunks 3600] [--out bench/bag_index_memory.json]

An hour of the recorder's default flush_period_s (1 s) is 3600 chunks; each chunk here holds
one message on each of the nine topics a flight records. Memory is what tracemalloc counts as
still allocated after the last flush (the writer's buffers are empty then), per chunk.
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
import tracemalloc
from pathlib import Path

from quad_bag.store import BagWriter

TOPICS = [f'/topic_{k}' for k in range(9)]
MESSAGE = b'\x00\x01\x00\x00\x05\x00\x00\x00data\x00'


def retained_bytes(folder: Path, chunks: int, compact: bool) -> int:
    """Bytes still allocated after `chunks` flushes, over what was allocated after the first."""
    writer = BagWriter(folder)
    writer.compact_index = compact
    for topic in TOPICS:
        writer.add_topic(topic, 'std_msgs/msg/String', [])
    tracemalloc.start()
    base = None
    for c in range(chunks):
        for k, topic in enumerate(TOPICS):
            ns = 1_000_000_000 + c * 1_000_000_000 + k
            writer.write(topic, MESSAGE, ns, ns)
        writer.flush()
        if base is None:
            base = tracemalloc.get_traced_memory()[0]
    retained = tracemalloc.get_traced_memory()[0] - base
    tracemalloc.stop()
    writer.close()
    return retained


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--chunks', type=int, default=3600, help='chunks (flushes) per writer')
    ap.add_argument('--out', type=Path, default=None, help='write the results as JSON here')
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        objects = retained_bytes(Path(tmp) / 'objects', args.chunks, compact=False)
        compact = retained_bytes(Path(tmp) / 'compact', args.chunks, compact=True)
    result = {
        'chunks': args.chunks,
        'objects_bytes': objects,
        'compact_bytes': compact,
        'objects_bytes_per_chunk': objects / args.chunks,
        'compact_bytes_per_chunk': compact / args.chunks,
        'ratio': objects / compact if compact else None,
        'machine': f'{platform.processor() or platform.machine()}, Python {platform.python_version()}',
        'date': time.strftime('%Y-%m-%d'),
    }
    print(json.dumps(result, indent=2))
    if args.out:
        args.out.write_text(json.dumps(result, indent=2) + '\n')


if __name__ == '__main__':
    main()
