"""Writing a rosbag2 (Jazzy) bag directory of MCAP files with the ``mcap`` library.

The layout is what ``ros2 bag record -s mcap`` makes: a directory holding
``metadata.yaml`` (rosbag2 metadata version 9) and ``<dir name>_0.mcap``,
``_1.mcap``, ... when a size or duration limit splits the recording. In each file:
profile ``ros2``; one schema per type (encoding ``ros2msg``, see msgdefs); one
channel per topic (message encoding ``cdr``, metadata ``offered_qos_profiles`` and
``topic_type_hash``); zstd-compressed chunks with message indexes; at the end a
``rosbag2`` metadata record (key ``serialized_metadata``: the bag's metadata as
YAML) and the summary with statistics.

Every record group mcap's Writer emits (a finished chunk and its message index,
the header) goes straight to the operating system, never into a user-space
buffer: a process killed at any moment leaves a file whose complete chunks are all
on disk, which bag_recover turns back into a complete file. flush() ends the
chunk being built early (the recorder does so every `chunk_period`), so that a
killed recorder loses at most that much; durable_counts() says how many
messages of each topic are in complete chunks, i.e. what survives a SIGKILL.
A failed write (a full disk) raises BagError naming the file.
"""
from dataclasses import dataclass, field
import os
from typing import Dict, List, Optional

from mcap import __version__ as MCAP_VERSION
from mcap.writer import CompressionType, Writer
import yaml

from emobot_common.files import write_atomic

from emobot_bag import msgdefs, qos as qos_yaml

METADATA_VERSION = 9        # rosbag2 metadata version of ROS 2 Jazzy
ROS_DISTRO = 'jazzy'
STORAGE_ID = 'mcap'
PROFILE = 'ros2'
SERIALIZATION = 'cdr'
LIBRARY = f'emobot_bag/0.1.0 (mcap-python {MCAP_VERSION})'
METADATA_FILE = 'metadata.yaml'
COMPRESSIONS = {'zstd': CompressionType.ZSTD, 'none': CompressionType.NONE}


class BagError(OSError):
    """A bag that cannot be written or read; the message names the file."""


@dataclass
class Topic:
    name: str
    type: str
    offered_qos: List[dict] = field(default_factory=list)
    type_hash: str = ''
    serialization_format: str = SERIALIZATION
    definition: str = ''


@dataclass
class FileInfo:
    """What metadata.yaml says about one .mcap file of the bag."""
    path: str                       # relative to the bag directory
    start: int = 0                  # first log time, ns
    end: int = 0                    # last log time, ns
    message_count: int = 0
    topic_counts: Dict[str, int] = field(default_factory=dict)

    def add(self, topic: str, log_time: int, count: int = 1):
        if self.message_count == 0:
            self.start = self.end = log_time
        else:
            self.start = min(self.start, log_time)
            self.end = max(self.end, log_time)
        self.message_count += count
        self.topic_counts[topic] = self.topic_counts.get(topic, 0) + count


def _time_fields(files):
    used = [f for f in files if f.message_count]
    if not used:
        return 0, 0
    start = min(f.start for f in used)
    return start, max(f.end for f in used) - start


def bag_metadata(topics, files) -> dict:
    """The ``rosbag2_bagfile_information`` mapping of metadata.yaml (version 9)."""
    start, duration = _time_fields(files)
    totals = {}
    for info in files:
        for name, count in info.topic_counts.items():
            totals[name] = totals.get(name, 0) + count
    return {
        'version': METADATA_VERSION,
        'storage_identifier': STORAGE_ID,
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(f.message_count for f in files),
        'topics_with_message_count': [
            {'topic_metadata': {'name': t.name, 'type': t.type,
                                'serialization_format': t.serialization_format,
                                'offered_qos_profiles': [dict(p) for p in t.offered_qos],
                                'type_description_hash': t.type_hash},
             'message_count': totals.get(t.name, 0)}
            for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [{'path': f.path,
                   'starting_time': {'nanoseconds_since_epoch': _time_fields([f])[0]},
                   'duration': {'nanoseconds': _time_fields([f])[1]},
                   'message_count': f.message_count} for f in files],
        'custom_data': None,
        'ros_distro': ROS_DISTRO,
    }


def write_metadata_yaml(bag_dir: str, topics, files):
    text = yaml.safe_dump({'rosbag2_bagfile_information': bag_metadata(topics, files)},
                          sort_keys=False, default_flow_style=False)
    write_atomic(os.path.join(bag_dir, METADATA_FILE), text.encode('utf-8'))


class _DirectSink:
    """A file sink without user-space buffering (mcap's Writer would add a BufferedWriter
    around a raw file, and the tail of the last chunk could then die with the process)."""

    def __init__(self, path: str):
        self._file = open(path, 'xb', buffering=0)
        self._position = 0

    def write(self, data) -> int:
        view = memoryview(data)
        while view:
            written = self._file.write(view)
            view = view[written:]
        self._position += len(data)
        return len(data)

    def tell(self) -> int:
        return self._position

    def flush(self):
        pass

    def close(self):
        self._file.close()


class McapFile:
    """One .mcap file of a bag: schemas, channels and messages, in rosbag2's form."""

    def __init__(self, path: str, chunk_size: int, compression: str):
        if compression not in COMPRESSIONS:
            raise BagError(f'compression {compression!r}: must be one of {sorted(COMPRESSIONS)}')
        self.path = path
        self._sink = _DirectSink(path)
        self._writer = Writer(self._sink, chunk_size=chunk_size,
                              compression=COMPRESSIONS[compression])
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._schemas: Dict[str, int] = {}
        self.channels: Dict[str, int] = {}

    @property
    def size(self) -> int:
        """Bytes on disk so far (the chunk being built is not counted)."""
        return self._sink.tell()

    def add_topic(self, topic: Topic):
        if topic.name in self.channels:
            return
        schema_id = self._schemas.get(topic.type)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                name=topic.type, encoding=msgdefs.ENCODING, data=topic.definition.encode('utf-8'))
            self._schemas[topic.type] = schema_id
        self.channels[topic.name] = self._writer.register_channel(
            topic=topic.name, message_encoding=topic.serialization_format, schema_id=schema_id,
            metadata={'offered_qos_profiles': qos_yaml.to_yaml(topic.offered_qos),
                      'topic_type_hash': topic.type_hash})

    def write(self, topic: str, data: bytes, log_time: int, publish_time: int,
              sequence: int) -> bool:
        """Add a message; True when a chunk (holding this message and all before) went to disk."""
        before = self._sink.tell()
        self._writer.add_message(channel_id=self.channels[topic], log_time=log_time, data=data,
                                 publish_time=publish_time, sequence=sequence & 0xFFFFFFFF)
        return self._sink.tell() != before

    def flush(self) -> bool:
        """End the chunk being built and write it out; True when there was one."""
        before = self._sink.tell()
        self._writer.flush()
        return self._sink.tell() != before

    def abort(self):
        """Stop without the summary (the file is then incomplete, as after a crash)."""
        self._sink.close()

    def close(self, metadata: dict):
        self._writer.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
            metadata, sort_keys=False, default_flow_style=False)})
        self._writer.finish()
        self._sink.close()


def check_new_bag_dir(bag_dir: str) -> None:
    """A bag is written into a new or empty directory only: a recording is never overwritten."""
    if os.path.exists(bag_dir) and (not os.path.isdir(bag_dir) or os.listdir(bag_dir)):
        raise BagError(
            f'{bag_dir}: exists and is not an empty directory; refusing to overwrite a recording')


class BagWriter:
    """A rosbag2 bag directory, split into several .mcap files by size or duration.

    split_size (bytes) ends a file at the first chunk boundary past the size;
    split_duration (ns of log time) starts a new file before a message that would
    make the current one longer. 0 disables either.
    """

    def __init__(self, bag_dir: str, chunk_size: int = 1024 * 1024, split_size: int = 0,
                 split_duration: int = 0, compression: str = 'zstd'):
        if chunk_size <= 0 or split_size < 0 or split_duration < 0:
            raise BagError(
                f'{bag_dir}: chunk_size must be > 0, split_size and split_duration >= 0')
        check_new_bag_dir(bag_dir)
        try:
            os.makedirs(bag_dir, exist_ok=True)
        except OSError as exc:
            raise BagError(
                f'{bag_dir}: cannot create the bag directory ({exc.strerror})') from None
        self.bag_dir = bag_dir
        self._base = os.path.basename(os.path.normpath(bag_dir)) or 'bag'
        self._chunk_size = chunk_size
        self._split_size = split_size
        self._split_duration = split_duration
        self._compression = compression
        self.topics: Dict[str, Topic] = {}
        self.files: List[FileInfo] = []
        self._current: Optional[McapFile] = None   # opened at the first message after a split
        self._closed = False
        self._durable: Dict[str, int] = {}          # messages per topic in complete chunks
        self._pending: Dict[str, int] = {}          # in the chunk being built
        self._guard(self._open_next)

    def _open_next(self):
        name = f'{self._base}_{len(self.files)}.mcap'
        self._current = McapFile(os.path.join(self.bag_dir, name), self._chunk_size,
                                 self._compression)
        self.files.append(FileInfo(path=name))
        for topic in self.topics.values():
            self._current.add_topic(topic)

    def _guard(self, action, *args):
        """Run a writing step; an OSError (a full disk, a vanished directory) becomes a BagError
        that names the file."""
        try:
            return action(*args)
        except OSError as exc:
            path = self._current.path if self._current is not None else self.bag_dir
            raise BagError(
                f'{path}: cannot write ({exc.strerror or exc}); the chunks written before are '
                'intact (bag_recover makes them a complete bag, --out elsewhere)') from None

    def _made_durable(self):
        for topic, count in self._pending.items():
            self._durable[topic] = self._durable.get(topic, 0) + count
        self._pending = {}

    def durable_counts(self) -> Dict[str, int]:
        """Messages per topic in complete chunks on disk: what a SIGKILL cannot take away."""
        return dict(self._durable)

    def _close_current(self):
        self._current.close(bag_metadata(self.topics.values(), self.files))
        self._current = None
        self._made_durable()

    def add_topic(self, name: str, type_name: str, offered_qos=(), type_hash: str = '') -> Topic:
        """Register a topic (idempotent); the definition and, if not given, the hash are
        looked up in the installed interfaces (msgdefs.DefinitionError if missing)."""
        if name in self.topics:
            return self.topics[name]
        topic = Topic(name=name, type=type_name,
                      offered_qos=[qos_yaml.profile(**p) for p in offered_qos],
                      type_hash=type_hash or msgdefs.type_hash(type_name),
                      definition=msgdefs.full_definition(type_name))
        self.topics[name] = topic
        if self._current is not None:
            self._current.add_topic(topic)
        return topic

    def write(self, topic: str, data: bytes, log_time: int, publish_time: Optional[int] = None,
              sequence: int = 0) -> bool:
        if topic not in self.topics:
            raise BagError(f'{self.bag_dir}: topic {topic!r} was not added')
        if self._closed:
            raise BagError(f'{self.bag_dir}: write after close')
        """Add a message; True when a chunk (or a whole file) went to disk with it."""
        return self._guard(self._write, topic, data, log_time, publish_time, sequence)

    def _write(self, topic, data, log_time, publish_time, sequence):
        durable = False
        info = self.files[-1]
        if (self._current is not None and self._split_duration and info.message_count
                and max(info.end, log_time) - min(info.start, log_time) > self._split_duration):
            self._close_current()
        if self._current is None:
            self._open_next()
            info = self.files[-1]
        self._pending[topic] = self._pending.get(topic, 0) + 1
        if self._current.write(topic, data, log_time,
                               log_time if publish_time is None else publish_time, sequence):
            self._made_durable()
            durable = True
        info.add(topic, log_time)
        if self._split_size and self._current.size >= self._split_size:
            self._close_current()
            durable = True
        return durable

    def flush(self) -> bool:
        """Write out the chunk being built (if any) now; True when something went to disk."""
        if self._closed or self._current is None:
            return False
        wrote = self._guard(self._current.flush)
        self._made_durable()
        return wrote

    def close(self) -> dict:
        """Finish the open file and write metadata.yaml; returns its mapping."""
        if not self._closed:
            self._closed = True
            if self._current is not None:
                self._guard(self._close_current)
            self._guard(write_metadata_yaml, self.bag_dir, self.topics.values(), self.files)
        return bag_metadata(self.topics.values(), self.files)
