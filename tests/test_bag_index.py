"""The bag writer keeps each chunk's index as its serialized record until the summary is written
(docs/reliability.md, soak): the file is byte for byte what the MCAP writer's own objects give,
and every reader reads it."""

from rosbags.highlevel import AnyReader

from quad_bag.store import BagWriter, read_bag

TOPICS = [f'/t{k}' for k in range(9)]


def _write(folder, compact: bool, chunks: int = 200) -> None:
    w = BagWriter(folder)
    w.compact_index = compact
    for topic in TOPICS:
        w.add_topic(topic, 'std_msgs/msg/String', [])
    ns = 1_000_000_000
    for c in range(chunks):
        for k, topic in enumerate(TOPICS):
            data = b'\x00\x01\x00\x00' + (6).to_bytes(4, 'little') + f'm{c:04d}'.encode() + b'\x00\x00\x00'
            w.write(topic, data, ns + c * 10_000_000 + k, ns + c * 10_000_000 + k)
        w.flush()
    w.close()


def test_compacted_chunk_indices_write_the_same_file(tmp_path):
    _write(tmp_path / 'objects', compact=False)
    _write(tmp_path / 'compact', compact=True)
    objects = (tmp_path / 'objects' / 'objects_0.mcap').read_bytes()
    compact = (tmp_path / 'compact' / 'compact_0.mcap').read_bytes()
    assert objects == compact and len(compact) > 200 * 100
    bag = read_bag(tmp_path / 'compact', allow_incomplete=False)
    assert {t: bag.topics[t].count for t in TOPICS} == dict.fromkeys(TOPICS, 200)
    with AnyReader([tmp_path / 'compact']) as reader:
        assert reader.message_count == 200 * len(TOPICS)
        assert sum(1 for _ in reader.messages()) == 200 * len(TOPICS)
