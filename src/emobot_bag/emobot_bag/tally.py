"""What the recorder received, wrote and missed, per topic.

``received`` counts messages taken from the middleware, ``written`` those that
went into the bag (a message is only not written when the bag refuses it, e.g.
after close), and ``dropped`` the messages a publisher sent that never arrived:
gaps in the publication sequence numbers DDS attaches to every sample. Sequence
numbers are per publisher and the middleware does not say which publisher a
sample came from, so gaps are only counted on topics with a single publisher.
"""
import os
from dataclasses import asdict, dataclass
from typing import Dict, Optional

from emobot_common.files import write_json_atomic

TALLY_FILE = 'recorder_tally.json'


@dataclass
class TopicTally:
    received: int = 0
    written: int = 0
    dropped: int = 0
    last_sequence: Optional[int] = None


class Tally:
    def __init__(self):
        self.topics: Dict[str, TopicTally] = {}

    def received(self, topic: str, sequence: Optional[int], single_publisher: bool):
        entry = self.topics.setdefault(topic, TopicTally())
        entry.received += 1
        if sequence is None:
            return
        if (single_publisher and entry.last_sequence is not None
                and sequence > entry.last_sequence + 1):
            entry.dropped += sequence - entry.last_sequence - 1
        entry.last_sequence = sequence

    def written(self, topic: str):
        self.topics.setdefault(topic, TopicTally()).written += 1

    def totals(self) -> dict:
        return {key: sum(getattr(t, key) for t in self.topics.values())
                for key in ('received', 'written', 'dropped')}

    def as_dict(self, closed: bool) -> dict:
        return {'closed': closed, 'totals': self.totals(),
                'topics': {name: {k: v for k, v in asdict(t).items() if k != 'last_sequence'}
                           for name, t in sorted(self.topics.items())}}

    def save(self, bag_dir: str, closed: bool) -> str:
        path = os.path.join(bag_dir, TALLY_FILE)
        write_json_atomic(path, self.as_dict(closed), indent=1)
        return path

    def lines(self):
        """The tally as log lines: one per topic and the totals."""
        for name, t in sorted(self.topics.items()):
            yield f'{name}: received {t.received}, written {t.written}, dropped {t.dropped}'
        totals = self.totals()
        yield (f'total: received {totals["received"]}, written {totals["written"]}, '
               f'dropped {totals["dropped"]} on {len(self.topics)} topics')
