"""The recorder's tally (emobot_bag.tally): counts it cannot know are never made up."""
import json

from emobot_bag.tally import Tally


def test_gaps_of_a_single_publisher_are_dropped_messages(tmp_path):
    tally = Tally()
    for seq in (1, 2, 5, 6):
        tally.received('/a', seq, True)
    tally.received('/c', None, True)
    assert tally.topics['/a'].dropped == 2
    assert tally.totals({'/a': 4}) == {'received': 5, 'written': 4, 'dropped': 2,
                                       'missed_at_start': 0}
    saved = json.loads(open(tally.save(str(tmp_path), True, {'/a': 4})).read())
    assert saved['closed'] is True
    assert saved['topics']['/a'] == {'received': 4, 'written': 4, 'dropped': 2,
                                     'missed_at_start': 0, 'several_publishers': False}
    assert list(tally.lines({'/a': 4}))[-1] == \
        'total: received 5, written 4, dropped 2, missed at start 0 on 2 topics'


def test_a_second_publisher_makes_no_false_drops():
    """cmd_vel once showed 2101 received, '33890 dropped': two publishers' numbers interleaved."""
    tally, publishers = Tally(), [1]
    for seq in range(1, 101):
        tally.received('/cmd_vel', seq, True, lambda: publishers[0])
    publishers[0] = 2                   # a second node starts publishing: its numbers start at 1
    for old, new in zip(range(101, 201), range(1, 101)):
        tally.received('/cmd_vel', new, True, lambda: publishers[0])
        tally.received('/cmd_vel', old, True, lambda: publishers[0])
    entry = tally.topics['/cmd_vel']
    assert entry.dropped == 0 and entry.several_publishers
    publishers[0] = 1                   # the second one has gone: gaps count again
    tally.publishers_seen('/cmd_vel', 1)
    for seq in (201, 202, 205):
        tally.received('/cmd_vel', seq, True, lambda: publishers[0])
    assert entry.dropped == 2 and entry.received == 303


def test_a_restarted_publisher_is_no_loss():
    tally = Tally()
    for seq in (1, 2, 3, 1, 2, 3):
        tally.received('/ivs/state', seq, True)
    assert tally.topics['/ivs/state'].dropped == 0


def test_messages_sent_before_the_first_one_received_are_missed_at_start():
    tally = Tally()
    for seq in (8, 9, 10):
        tally.received('/clock', seq, True)
    tally.received('/tool', 5, True, lambda: 2)     # several publishers: nothing can be said
    assert tally.topics['/clock'].missed_at_start == 7 and tally.topics['/clock'].dropped == 0
    assert tally.topics['/tool'].missed_at_start == 0


def test_per_node_topics_count_only_what_was_received():
    tally = Tally()
    for seq in (1, 50, 3):
        tally.received('/rosout', seq, False)
    entry = tally.topics['/rosout']
    assert (entry.received, entry.dropped, entry.missed_at_start) == (3, 0, 0)
