"""bag_recover DIR: make a bag whose recorder was killed complete again.

A recorder killed with SIGKILL leaves its last .mcap file without the summary,
the footer and the ``rosbag2`` metadata record, and the bag without
metadata.yaml. Every chunk the writer had finished is on disk (see bag.py), so
reading the file record by record up to the first incomplete or corrupt record
(chunk CRCs are checked) gives every message of every complete chunk. Those are
written into a new file in the bag's own form, which then replaces the broken one
(the broken one is kept beside it as ``<name>.mcap.broken``); files that are
already complete are left alone. Then metadata.yaml is written for all files.

With ``--out OUT`` nothing in DIR is changed: the complete bag is written into
the new directory OUT instead (for a bag on a full or read-only disk).

Usage: bag_recover DIR [--out OUT]  (exit 0: the bag is complete; 1: DIR is not a bag,
or OUT cannot be written)
"""
import argparse
import json
import os
import re
import shutil
import sys

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
import yaml

from emobot_common.files import write_json_atomic

from emobot_bag.bag import (
    BagError,
    FileInfo,
    McapFile,
    Topic,
    bag_metadata,
    check_new_bag_dir,
    write_metadata_yaml,
)
from emobot_bag.tally import TALLY_FILE

MAGIC = b'\x89MCAP0\r\n'
_INDEX = re.compile(r'_(\d+)\.mcap$')


def bag_files(bag_dir: str):
    """The .mcap files of a bag directory in split order (``name_0``, ``name_1``, ...)."""
    if not os.path.isdir(bag_dir):
        raise BagError(f'{bag_dir}: not a directory')
    names = [n for n in os.listdir(bag_dir) if n.endswith('.mcap')]
    if not names:
        raise BagError(f'{bag_dir}: no .mcap files')

    def order(name):
        match = _INDEX.search(name)
        return (int(match.group(1)) if match else -1, name)

    return sorted(names, key=order)


def _topic_of(channel: Channel, schema: Schema) -> Topic:
    text = channel.metadata.get('offered_qos_profiles', '')
    try:
        offered = yaml.safe_load(text) if text else []
    except yaml.YAMLError:
        offered = []
    return Topic(name=channel.topic, type=schema.name if schema else '',
                 offered_qos=offered if isinstance(offered, list) else [],
                 type_hash=channel.metadata.get('topic_type_hash', ''),
                 serialization_format=channel.message_encoding,
                 definition=schema.data.decode('utf-8', 'replace') if schema else '')


def is_complete(path: str) -> bool:
    """True when the file ends with the MCAP magic after a readable summary."""
    try:
        with open(path, 'rb') as handle:
            handle.seek(0, os.SEEK_END)
            if handle.tell() < 2 * len(MAGIC):
                return False
            handle.seek(-len(MAGIC), os.SEEK_END)
            if handle.read() != MAGIC:
                return False
            handle.seek(0)
            return make_reader(handle).get_summary() is not None
    except (McapError, OSError, ValueError, EOFError):
        return False


def _summary_info(name: str, path: str, topics: dict) -> FileInfo:
    with open(path, 'rb') as handle:
        summary = make_reader(handle).get_summary()
    info = FileInfo(path=name)
    stats = summary.statistics
    for channel_id, channel in summary.channels.items():
        topics.setdefault(channel.topic,
                          _topic_of(channel, summary.schemas.get(channel.schema_id)))
        count = stats.channel_message_counts.get(channel_id, 0) if stats else 0
        info.topic_counts[channel.topic] = info.topic_counts.get(channel.topic, 0) + count
    if stats and stats.message_count:
        info.message_count = stats.message_count
        info.start, info.end = stats.message_start_time, stats.message_end_time
    return info


def _readable_records(path: str):
    """Schemas, channels and messages up to the first incomplete or corrupt record."""
    with open(path, 'rb') as handle:
        try:
            for record in StreamReader(handle, validate_crcs=True).records:
                if isinstance(record, (Schema, Channel, Message)):
                    yield record
        except Exception:  # noqa: BLE001 - any damage ends the readable part (truncation, CRC, zstd)
            return


def recover_file(name: str, path: str, chunk_size: int, topics: dict, files_so_far,
                 out_path=None) -> FileInfo:
    """Rewrite one broken file (into `out_path`, else in place); returns what it now holds."""
    tmp = (out_path or path) + '.recovering'
    if os.path.exists(tmp):
        os.remove(tmp)
    out = McapFile(tmp, chunk_size=chunk_size, compression='zstd')
    schemas, channels = {}, {}
    info = FileInfo(path=name)
    try:
        for record in _readable_records(path):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
                topic = topics.setdefault(record.topic,
                                          _topic_of(record, schemas.get(record.schema_id)))
                out.add_topic(topic)
            elif record.channel_id in channels:
                topic = channels[record.channel_id].topic
                out.write(topic, record.data, record.log_time, record.publish_time,
                          record.sequence)
                info.add(topic, record.log_time)
        out.close(bag_metadata(topics.values(), list(files_so_far) + [info]))
    except BaseException:
        out.abort()
        os.remove(tmp)
        raise
    if out_path is None:
        os.replace(path, path + '.broken')
        os.replace(tmp, path)
    else:
        os.replace(tmp, out_path)
    return info


def _correct_tally(bag_dir: str, out_dir: str, files) -> None:
    """The recorder's last tally, with `written` set to what the bag now holds: a killed recorder
    saved it up to one chunk before its end."""
    path = os.path.join(bag_dir, TALLY_FILE)
    try:
        with open(path) as stream:
            tally = json.load(stream)
        topics = tally['topics']
    except (OSError, ValueError, KeyError, TypeError):
        return                      # no tally (or not ours): nothing to correct
    held = {}
    for info in files:
        for topic, count in info.topic_counts.items():
            held[topic] = held.get(topic, 0) + count
    for name in set(topics) | set(held):
        entry = topics.setdefault(name, {'received': held.get(name, 0)})
        entry['written'] = held.get(name, 0)
    tally.setdefault('totals', {})['written'] = sum(held.values())
    tally['recovered'] = True
    write_json_atomic(os.path.join(out_dir, TALLY_FILE), tally, indent=1)


def recover(bag_dir: str, chunk_size: int = 1024 * 1024, out_dir: str = None):
    """Make every file of the bag complete and write metadata.yaml (all into `out_dir` if given,
    a new or empty directory; then `bag_dir` is only read).

    Returns (metadata mapping, names of the files that were rewritten).
    """
    names = bag_files(bag_dir)
    if out_dir is not None:
        check_new_bag_dir(out_dir)
        os.makedirs(out_dir, exist_ok=True)
    topics, files, rewritten = {}, [], []
    for name in names:
        path = os.path.join(bag_dir, name)
        target = None if out_dir is None else os.path.join(out_dir, name)
        if is_complete(path):
            files.append(_summary_info(name, path, topics))
            if target is not None:
                shutil.copyfile(path, target)
        else:
            files.append(recover_file(name, path, chunk_size, topics, files, target))
            rewritten.append(name)
    write_metadata_yaml(out_dir or bag_dir, topics.values(), files)
    _correct_tally(bag_dir, out_dir or bag_dir, files)
    return bag_metadata(topics.values(), files), rewritten


def main(argv=None):
    parser = argparse.ArgumentParser(prog='bag_recover', description=__doc__.split('\n\n')[0])
    parser.add_argument('bag', help='bag directory (holds <name>_N.mcap)')
    parser.add_argument(
        '--out', default=None,
        help='write the complete bag into this new directory and leave BAG as it is')
    args = parser.parse_args(argv)
    try:
        metadata, rewritten = recover(args.bag, out_dir=args.out)
    except BagError as exc:
        print(f'bag_recover: {exc}', file=sys.stderr)
        return 1
    except OSError as exc:
        where = exc.filename or args.out or args.bag
        print(f'bag_recover: {where}: {exc.strerror or exc}', file=sys.stderr)
        return 1
    for name in rewritten:
        print(f'bag_recover: rewrote {name}' + (f' into {args.out}' if args.out else
                                                f' (the damaged original is {name}.broken)'))
    print(f'bag_recover: {args.out or args.bag} is complete: '
          f'{metadata["message_count"]} messages in {len(metadata["files"])} file(s), '
          f'{len(metadata["topics_with_message_count"])} topics')
    return 0


if __name__ == '__main__':
    sys.exit(main())
