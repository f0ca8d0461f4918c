"""What the recorder received, wrote and missed, per topic.

- ``received``: messages taken from the middleware.
- ``written``: messages in complete chunks of the bag (BagWriter.durable_counts):
  while recording, what a SIGKILL cannot take away (exactly what bag_recover
  gets back); once the bag is closed, everything that went in.
- ``dropped``: messages a publisher sent that never arrived, from the gaps in the
  publication sequence numbers DDS gives every sample. Those numbers are per
  publisher, and the middleware does not say which publisher a sample came from,
  so a gap counts only while the topic has one publisher: a sequence that jumps
  (or goes back) makes the recorder ask the graph how many publishers the topic
  has right then (rarely: in order, nothing is asked). With several, the topic
  is marked ``several_publishers`` and its gaps are not counted until the graph
  shows one publisher again; a number that goes back with one publisher is a
  new publisher in place of the old one (a restarted node), not a loss.
- ``missed_at_start``: a publisher's sequence starts at 1, so a first message
  numbered n > 1 from the topic's only publisher means n - 1 messages were sent
  before the recorder got any (the start of a run the bag does not hold).

Topics every node publishes on (/rosout, /parameter_events) count nothing but
``received``: a message can come from a node not yet discovered.
"""
from dataclasses import dataclass
import os
from typing import Callable, Dict, Optional

from emobot_common.files import write_json_atomic

TALLY_FILE = 'recorder_tally.json'


@dataclass
class TopicTally:
    received: int = 0
    dropped: int = 0
    missed_at_start: int = 0
    several_publishers: bool = False
    last_sequence: Optional[int] = None
    counting: bool = True           # False while the topic has (or may have) several publishers

    def public(self, written: int) -> dict:
        return {'received': self.received, 'written': written, 'dropped': self.dropped,
                'missed_at_start': self.missed_at_start,
                'several_publishers': self.several_publishers}


class Tally:
    def __init__(self):
        self.topics: Dict[str, TopicTally] = {}

    def received(self, topic: str, sequence: Optional[int], count_gaps: bool,
                 publishers: Callable[[], int] = lambda: 1):
        """One message taken; `publishers()` is asked (only on an irregular sequence) how many
        publishers the topic has now."""
        entry = self.topics.setdefault(topic, TopicTally())
        entry.received += 1
        if sequence is None or not count_gaps or not entry.counting:
            return
        last, entry.last_sequence = entry.last_sequence, sequence
        if last is None:
            if entry.received == 1 and sequence > 1 and publishers() == 1:
                entry.missed_at_start = sequence - 1
            return
        if sequence == last + 1:
            return
        if publishers() != 1:
            entry.several_publishers = True
            entry.counting = False
            entry.last_sequence = None
        elif sequence > last + 1:
            entry.dropped += sequence - last - 1
        # else: a new single publisher in place of the old one; its numbers start again

    def publishers_seen(self, topic: str, count: int):
        """From discovery: with one publisher again, gaps count from the next message on."""
        entry = self.topics.get(topic)
        if entry is None:
            return
        if count > 1:
            entry.several_publishers = True
            if entry.counting:
                entry.counting, entry.last_sequence = False, None
        elif count == 1 and not entry.counting:
            entry.counting, entry.last_sequence = True, None

    def totals(self, written: Dict[str, int]) -> dict:
        return {'received': sum(t.received for t in self.topics.values()),
                'written': sum(written.get(name, 0) for name in self.topics),
                'dropped': sum(t.dropped for t in self.topics.values()),
                'missed_at_start': sum(t.missed_at_start for t in self.topics.values())}

    def as_dict(self, closed: bool, written: Dict[str, int]) -> dict:
        return {'closed': closed, 'totals': self.totals(written),
                'topics': {name: t.public(written.get(name, 0))
                           for name, t in sorted(self.topics.items())}}

    def save(self, bag_dir: str, closed: bool, written: Dict[str, int]) -> str:
        path = os.path.join(bag_dir, TALLY_FILE)
        write_json_atomic(path, self.as_dict(closed, written), indent=1)
        return path

    def lines(self, written: Dict[str, int]):
        """The tally as log lines: one per topic and the totals."""
        for name, t in sorted(self.topics.items()):
            extra = ((f', missed at start {t.missed_at_start}' if t.missed_at_start else '')
                     + (' (several publishers: gaps counted only while one)'
                        if t.several_publishers else ''))
            yield (f'{name}: received {t.received}, written {written.get(name, 0)}, '
                   f'dropped {t.dropped}' + extra)
        totals = self.totals(written)
        yield (f'total: received {totals["received"]}, written {totals["written"]}, '
               f'dropped {totals["dropped"]}, missed at start {totals["missed_at_start"]} '
               f'on {len(self.topics)} topics')
