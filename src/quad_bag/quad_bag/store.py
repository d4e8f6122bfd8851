"""Write and read rosbag2 MCAP bags (pure Python: the ``mcap`` library, no rclpy, no graph).

A bag is a folder ``<bag>/`` holding ``metadata.yaml`` and ``<bag>_0.mcap``; a bare ``.mcap``
file is read too. Reading survives a file that was never finished (killed recorder): every
complete record before the damage is returned and ``complete`` is False.
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from quad_bag import schema as schemas
from quad_bag.qos import parse_profiles, profiles_yaml

ROS_DISTRO = 'jazzy'
MCAP_MAGIC = b'\x89MCAP0\r\n'


class BagError(Exception):
    """A bag cannot be read or written; the message is one line for the user."""


@dataclass
class TopicInfo:
    name: str
    type: str
    qos_yaml: str = ''
    type_hash: str = ''
    count: int = 0
    bytes: int = 0


@dataclass
class BagMessage:
    topic: str
    log_ns: int
    publish_ns: int
    data: bytes


class _SerializedRecord:
    """An MCAP record kept as the bytes the summary will write (what ChunkIndex.write gives)."""

    __slots__ = ('data',)

    def __init__(self, record: object) -> None:
        from mcap.data_stream import RecordBuilder

        builder = RecordBuilder()
        record.write(builder)
        self.data = builder.end()

    def write(self, builder: object) -> None:
        builder.write(self.data)


class BagWriter:
    """Append serialized messages to a new bag folder; close() writes summary and metadata.yaml.

    flush() ends the current chunk and hands it to the kernel (a killed process loses nothing
    flushed); a background thread then fsyncs it (a power cut loses nothing synced). The fsync
    is off the caller's thread because it can take tens of milliseconds, during which a recorder
    that is not taking messages makes reliable publishers block."""

    def __init__(self, folder: str | os.PathLike, chunk_size: int = 1024 * 1024) -> None:
        from mcap.writer import CompressionType, Writer

        self.folder = Path(folder)
        if self.folder.exists() and (not self.folder.is_dir() or any(self.folder.iterdir())):
            raise BagError(f'{self.folder} already exists; a bag is never written over')
        self.folder.mkdir(parents=True, exist_ok=True)
        self.file_name = f'{self.folder.name}_0.mcap'
        self._fh = open(self.folder / self.file_name, 'wb')  # noqa: SIM115 -- open until close()
        self._writer = Writer(self._fh, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library='quad-cascade')
        self.compact_index = True
        self._compacted = 0  # chunk indices kept as bytes so far
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.topics: dict[str, TopicInfo] = {}
        self.first_ns: int | None = None
        self.last_ns: int | None = None
        self.closed = False
        self._sync_wanted = threading.Event()
        self._syncer = threading.Thread(target=self._sync_loop, daemon=True)
        self._syncer.start()

    def _sync_loop(self) -> None:
        while True:
            self._sync_wanted.wait()
            self._sync_wanted.clear()
            if self.closed:
                return
            try:
                os.fsync(self._fh.fileno())
            except (OSError, ValueError):
                return

    def add_topic(self, name: str, type_name: str, qos_profiles: list[dict]) -> None:
        if name in self._channels:
            return
        pkg, short = schemas.split_type(type_name)
        full = f'{pkg}/msg/{short}'
        if full not in self._schemas:
            self._schemas[full] = self._writer.register_schema(
                name=full, encoding='ros2msg', data=schemas.definition(full).encode()
            )
        qos = profiles_yaml(qos_profiles)
        th = schemas.type_hash(full)
        self._channels[name] = self._writer.register_channel(
            topic=name,
            message_encoding='cdr',
            schema_id=self._schemas[full],
            metadata={'offered_qos_profiles': qos, 'topic_type_hash': th},
        )
        self.topics[name] = TopicInfo(name, full, qos, th)

    def write(self, topic: str, data: bytes, log_ns: int, publish_ns: int) -> None:
        info = self.topics[topic]
        self._writer.add_message(
            channel_id=self._channels[topic], log_time=log_ns, data=data, publish_time=publish_ns, sequence=info.count
        )
        info.count += 1
        info.bytes += len(data)
        self.first_ns = log_ns if self.first_ns is None else min(self.first_ns, log_ns)
        self.last_ns = log_ns if self.last_ns is None else max(self.last_ns, log_ns)

    def flush(self) -> None:
        self._writer.flush()
        if self.compact_index:
            self._compact_chunk_indices()
        self._sync_wanted.set()

    def _compact_chunk_indices(self) -> None:
        """The MCAP writer keeps a ChunkIndex per chunk until close() writes the summary: a
        dataclass with a dict of offsets per channel, 956 B each with nine topics, which made a
        recorder flushing every second grow by megabytes an hour. Each is kept as its serialized
        record instead, 248 B (the same bytes in the file; bench/bag_index_memory.py). The list is the writer's own
        (mcap 1.6, pinned); another version without it keeps its objects."""
        indices = getattr(self._writer, '_Writer__chunk_indices', None)
        if not isinstance(indices, list):
            return
        for k in range(self._compacted, len(indices)):
            indices[k] = _SerializedRecord(indices[k])
        self._compacted = len(indices)

    def abandon(self) -> None:
        """Stop without finishing the file (the disk refused a write): what is on disk stays, for
        ./quad bag repair; no metadata.yaml is written."""
        if self.closed:
            return
        self.closed = True
        self._sync_wanted.set()
        self._syncer.join(timeout=5.0)
        # Its buffer cannot be written either; the file is closed all the same.
        with contextlib.suppress(OSError):
            self._fh.close()

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        self._sync_wanted.set()
        self._syncer.join(timeout=5.0)
        self._writer.finish()
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self._fh.close()
        write_metadata(self.folder, self.file_name, list(self.topics.values()), self.first_ns or 0, self.last_ns or 0)


def metadata_dict(file_name: str, topics: list[TopicInfo], first_ns: int, last_ns: int) -> dict:
    """metadata.yaml content with every key of version 9."""
    total = sum(t.count for t in topics)
    duration = max(0, last_ns - first_ns)
    return {
        'rosbag2_bagfile_information': {
            'version': 9,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': first_ns},
            'message_count': total,
            'topics_with_message_count': [
                {
                    'topic_metadata': {
                        'name': t.name,
                        'type': t.type,
                        'serialization_format': 'cdr',
                        'offered_qos_profiles': parse_profiles(t.qos_yaml),
                        'type_description_hash': t.type_hash,
                    },
                    'message_count': t.count,
                }
                for t in topics
            ],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [file_name],
            'files': [
                {
                    'path': file_name,
                    'starting_time': {'nanoseconds_since_epoch': first_ns},
                    'duration': {'nanoseconds': duration},
                    'message_count': total,
                }
            ],
            'custom_data': {},
            'ros_distro': ROS_DISTRO,
        }
    }


def write_metadata(folder: Path, file_name: str, topics: list[TopicInfo], first_ns: int, last_ns: int) -> None:
    tmp = folder / 'metadata.yaml.tmp'
    tmp.write_text(yaml.safe_dump(metadata_dict(file_name, topics, first_ns, last_ns), sort_keys=False))
    tmp.replace(folder / 'metadata.yaml')


@dataclass
class Bag:
    """Everything a bag holds, loaded into memory (bags here are small)."""

    path: Path
    mcap_path: Path
    topics: dict[str, TopicInfo]
    messages: list[BagMessage] = field(default_factory=list)
    complete: bool = True  # False: no summary (the writer never finished)
    problem: str = ''  # what stopped reading early, if anything
    has_metadata: bool = False

    @property
    def start_ns(self) -> int:
        return self.messages[0].log_ns if self.messages else 0

    @property
    def end_ns(self) -> int:
        return self.messages[-1].log_ns if self.messages else 0

    def of(self, topic: str) -> list[BagMessage]:
        return [m for m in self.messages if m.topic == topic]


def _resolve(path: str | os.PathLike) -> tuple[Path, Path, bool]:
    p = Path(path)
    if not p.exists():
        raise BagError(f'{p}: no such file or folder')
    if p.is_dir():
        meta = p / 'metadata.yaml'
        if not meta.exists():
            mcaps = sorted(p.glob('*.mcap'))
            hint = f' (it holds {mcaps[0].name}: ./quad bag repair {p})' if mcaps else ''
            raise BagError(f'{p}: not a bag folder, no metadata.yaml{hint}')
        try:
            info = yaml.safe_load(meta.read_text())['rosbag2_bagfile_information']
            rel = info['relative_file_paths'][0]
        except Exception:
            raise BagError(f'{meta}: not a rosbag2 metadata.yaml') from None
        if info.get('storage_identifier') != 'mcap':
            raise BagError(f'{p}: storage {info.get("storage_identifier")!r} is not mcap')
        return p, p / rel, True
    return p, p, False


def read_bag(path: str | os.PathLike, allow_incomplete: bool = True) -> Bag:
    """Load a bag folder or .mcap file; raises BagError with one readable line."""
    from mcap.records import Channel, Footer, Header, Message, Schema, Statistics
    from mcap.stream_reader import StreamReader

    folder, mcap_path, has_meta = _resolve(path)
    if not mcap_path.exists():
        raise BagError(f'{mcap_path}: listed in metadata.yaml but missing')
    size = mcap_path.stat().st_size
    if size == 0:
        raise BagError(f'{mcap_path}: empty file')
    with open(mcap_path, 'rb') as fh:
        if fh.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise BagError(f'{mcap_path}: not an MCAP file')
    schemas_by_id: dict[int, str] = {}
    channels: dict[int, TopicInfo] = {}
    messages: list[BagMessage] = []
    complete = False
    problem = ''
    header_seen = False
    with open(mcap_path, 'rb') as fh:
        # Chunk CRCs checked: a flipped bit ends the readable part, never yields an altered message.
        reader = StreamReader(fh, record_size_limit=1 << 30, validate_crcs=True)
        try:
            for record in reader.records:
                if isinstance(record, Header):
                    header_seen = True
                    if record.profile != 'ros2':
                        raise BagError(f'{mcap_path}: MCAP profile {record.profile!r} is not ros2')
                elif isinstance(record, Schema):
                    schemas_by_id[record.id] = record.name
                elif isinstance(record, Channel):
                    if record.id not in channels:
                        channels[record.id] = TopicInfo(
                            record.topic,
                            schemas_by_id.get(record.schema_id, ''),
                            record.metadata.get('offered_qos_profiles', ''),
                            record.metadata.get('topic_type_hash', ''),
                        )
                elif isinstance(record, Message):
                    info = channels.get(record.channel_id)
                    if info is None:
                        continue
                    info.count += 1
                    info.bytes += len(record.data)
                    messages.append(BagMessage(info.name, record.log_time, record.publish_time, record.data))
                elif isinstance(record, (Statistics, Footer)):
                    complete = True
        except BagError:
            raise
        except Exception as e:
            problem = f'{type(e).__name__}: {" ".join(str(e).split())}'[:200]
    if not header_seen:
        raise BagError(f'{mcap_path}: no MCAP header ({problem or "unreadable"})')
    if not complete and not allow_incomplete:
        raise BagError(f'{mcap_path}: unfinished bag ({problem or "no summary"}); ./quad bag repair {folder}')
    messages.sort(key=lambda m: m.log_ns)
    return Bag(folder, mcap_path, {t.name: t for t in channels.values()}, messages, complete, problem, has_meta)


def repair(path: str | os.PathLike) -> Path:
    """Write a finished copy of an unfinished bag beside it (never over it); return its folder."""
    p = Path(path)
    if p.is_dir() and not (p / 'metadata.yaml').exists():
        mcaps = sorted(p.glob('*.mcap'))
        if not mcaps:
            raise BagError(f'{p}: no .mcap file to repair')
        source = mcaps[0]
    else:
        source = _resolve(p)[1]
    bag = read_bag(source)
    base = p if p.is_dir() else p.with_suffix('')
    target = base.with_name(base.name + '_repaired')
    n = 1
    while target.exists():
        n += 1
        target = base.with_name(f'{base.name}_repaired{n}')
    w = BagWriter(target)
    for t in bag.topics.values():
        w.add_topic(t.name, t.type, parse_profiles(t.qos_yaml))
    for m in bag.messages:
        w.write(m.topic, m.data, m.log_ns, m.publish_ns)
    w.close()
    return target


def iter_decoded(bag: Bag, topic: str) -> Iterator[tuple[BagMessage, object]]:
    """(record, message object) for every message of topic (CDR decoded by rclpy's serializer)."""
    from rclpy.serialization import deserialize_message

    cls = schemas.message_class(bag.topics[topic].type)
    for m in bag.of(topic):
        yield m, deserialize_message(m.data, cls)
