"""A scripted EMOBOT run of N ticks with a ground truth known in closed form.

The publisher (scenario_publisher.py) sends it as real messages of the contract's
types; the tests compare what the recorder wrote and what analyze computed with
the numbers here. Tick k has stamp t_k = k * PERIOD.
"""
import json

PERIOD = 0.05
SPEED = 0.2                          # m/s, along +x for the first half, then along +y
FOOD_TICKS = (range(10, 20), range(40, 50))
HOME_TICKS = (range(60, 70),)
CONTACT_TICKS = (30, 80)             # the cumulative contact count steps up here
DRIVES = {'fatigue': 0.5, 'hunger': -0.25, 'homesickness': 0.0, 'curiosity': 1.0}
EMOTIONS = {'fear': 0.1, 'anger': -0.1, 'boredom': 0.2, 'happiness': 0.3}
FIRST, SECOND = 'wall_follow_left', 'random_move'
MATRIX_INFO = {'axes': ['hunger'], 'levels': ['vL', 'L', 'H', 'vH'], 'behaviours': [FIRST, SECOND]}
MATRIX = [[99.0, 95.0], [96.0, 98.0], [95.5, 97.5], [95.0, 100.0]]   # [box][behaviour]
ARENA = [(0.0, 0.0), (3.0, 0.0), (3.0, 4.0), (0.0, 4.0), (0.0, 0.0)]
IR_TOPICS = ('ir/range_00', 'ir/range_09')


def stamp(k):
    return k * PERIOD


def position(k, ticks):
    half = ticks // 2
    step = SPEED * PERIOD
    if k < half:
        return 0.5 + step * k, 0.5
    return 0.5 + step * (half - 1), 0.5 + step * (k - half + 1)


def behaviour(k, ticks):
    return FIRST if k < ticks // 2 else SECOND


def in_any(k, ranges):
    return any(k in r for r in ranges)


def contacts(k):
    return sum(1 for c in CONTACT_TICKS if k >= c)


def matrix_info_json():
    return json.dumps(MATRIX_INFO)


def expected_summary(ticks):
    """What analyze must find in a recording of this scenario."""
    half = ticks // 2
    return {
        'food_found': sum(1 for r in FOOD_TICKS if r.start < ticks),
        'home_visits': sum(1 for r in HOME_TICKS if r.start < ticks),
        'contacts': contacts(ticks - 1),
        'time_per_behaviour': {FIRST: half * PERIOD, SECOND: (ticks - half - 1) * PERIOD},
        'mean_abs_drive': sum(abs(v) for v in DRIVES.values()) / len(DRIVES),
        'distance_travelled': SPEED * PERIOD * (ticks - 1),
        'duration': (ticks - 1) * PERIOD,
    }


def messages_per_topic(ticks):
    """How many messages the publisher sends on each topic (absolute names)."""
    per_tick = ['/clock', '/odom', '/ground_truth/odom', '/light/right', '/contacts', '/cmd_vel',
                '/virtual/food', '/virtual/home', '/virtual/state', '/ivs/state', '/ivs/hunger',
                '/selection'] + ['/' + t for t in IR_TOPICS]
    counts = {name: ticks for name in per_tick}
    counts['/behaviour'] = 2 if ticks > ticks // 2 else 1
    counts['/selector/matrix'] = 1
    counts['/selector/matrix_info'] = 1
    counts['/arena/markers'] = 1
    return counts
