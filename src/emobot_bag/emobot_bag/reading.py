"""Reading a recorded bag with the independent decoders (mcap's reader + mcap_ros2).

Nothing here shares code with the writer, so a bag that reads back correctly
through this module is a bag other ROS 2 tools can read too.
"""
import os
from typing import Dict, Iterable, List, Tuple

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import yaml

from emobot_bag.bag import METADATA_FILE, BagError
from emobot_bag.recover import bag_files


def mcap_paths(bag: str) -> List[str]:
    """The .mcap files of a bag directory (in metadata.yaml's order) or a single .mcap file."""
    if os.path.isfile(bag):
        return [bag]
    meta = os.path.join(bag, METADATA_FILE)
    if os.path.isfile(meta):
        try:
            with open(meta, encoding='utf-8') as handle:
                names = (yaml.safe_load(handle)
                         ['rosbag2_bagfile_information']['relative_file_paths'])
        except (yaml.YAMLError, KeyError, TypeError) as exc:
            raise BagError(f'{meta}: not rosbag2 metadata ({exc})') from None
    else:
        names = bag_files(bag)
    return [os.path.join(bag, name) for name in names]


def stamp_of(msg, log_time: int) -> float:
    """Seconds: the header stamp of a stamped message, else the log (receive) time."""
    header = getattr(msg, 'header', None)
    if header is not None:
        return header.stamp.sec + header.stamp.nanosec * 1e-9
    return log_time * 1e-9


def _decoded(path, **options):
    try:
        with open(path, 'rb') as handle:
            reader = make_reader(handle, decoder_factories=[DecoderFactory()])
            for _, channel, message, decoded in reader.iter_decoded_messages(**options):
                yield (channel.topic,
                       (stamp_of(decoded, message.log_time), message.log_time, decoded))
    except (McapError, OSError, ValueError, EOFError) as exc:
        raise BagError(f'{path}: cannot be read ({exc}); a bag whose recorder was killed '
                       'needs bag_recover first') from None


def read_messages(bag: str, topics: Iterable[str],
                  last_only: Iterable[str] = ()) -> Dict[str, List[Tuple[float, int, object]]]:
    """{topic: [(time s, log time ns, decoded message)]} in log-time order
    over all files of the bag.

    Of the topics in `last_only` only the last message is decoded (a run's marker
    arrays and matrices are large and only the last one is plotted).
    """
    paths = mcap_paths(bag)
    last_only = set(last_only)
    every = sorted(set(topics) - last_only)
    result: Dict[str, List[Tuple[float, int, object]]] = {}
    for path in paths:
        if every:
            for topic, item in _decoded(path, topics=every, log_time_order=True):
                result.setdefault(topic, []).append(item)
    for topic in sorted(last_only):
        for path in reversed(paths):
            found = next(_decoded(path, topics=[topic], log_time_order=True, reverse=True), None)
            if found is not None:
                result[topic] = [found[1]]
                break
    return result


def bag_topics(bag: str) -> set:
    """Topics with at least one message, from the summaries' statistics."""
    names = set()
    for path in mcap_paths(bag):
        with open(path, 'rb') as handle:
            summary = make_reader(handle).get_summary()
        if summary is None or summary.statistics is None:
            raise BagError(
                f'{path}: no summary; a bag whose recorder was killed needs bag_recover first')
        counts = summary.statistics.channel_message_counts
        names.update(c.topic for i, c in summary.channels.items() if counts.get(i, 0))
    return names


def time_span(bag: str) -> Tuple[float, float]:
    """(first, last) log time of the bag in seconds, from the summaries' statistics."""
    first, last = None, 0
    for path in mcap_paths(bag):
        with open(path, 'rb') as handle:
            summary = make_reader(handle).get_summary()
        stats = summary.statistics if summary is not None else None
        if stats and stats.message_count:
            first = (stats.message_start_time if first is None
                     else min(first, stats.message_start_time))
            last = max(last, stats.message_end_time)
    return (first or 0) * 1e-9, last * 1e-9
