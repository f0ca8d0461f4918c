"""The parts of a split graph (`run --nodes`) must describe the same graph.

Each part builds the whole graph's description from its own options and starts its share of it,
so two parts given different options (another seed, world or controller, one recording and the
other not) would make a graph no single run makes, and two parts that both start a node would
put two nodes of one name on the domain. Each part announces what it starts and the options
that shape the graph (`announcement`); each checks the others' announcements against its own
(`disagreements`). Pure: parts_node.py carries the announcements over DDS.
"""
import hashlib
import json
from typing import Optional

from emobot_bringup.graph import RunOptions

TOPIC = 'run/parts'
"""std_msgs/String, JSON of an announcement; latched, one sample a part."""
SHAPING = ('speed', 'world', 'seed', 'driver', 'record', 'stamped', 'controller', 'robot',
           'value_set')
"""The RunOptions every node's parameters depend on. Not the duration (the part without the
sensor source runs until stopped), the bag, the serial port or the Foxglove port (each belongs
to the part that starts its node)."""


def file_digest(path: Optional[str]) -> Optional[str]:
    """The SHA-256 of a file's bytes (the parts may run on machines with other paths); None for
    no file. OSError when it cannot be read."""
    if path is None:
        return None
    with open(path, 'rb') as stream:
        return hashlib.sha256(stream.read()).hexdigest()


def announcement(part: str, nodes, options: RunOptions, params_file: Optional[str]) -> dict:
    """What one part says of itself: `part` names it (host and process), `nodes` are the nodes
    it starts."""
    return {'part': part, 'nodes': sorted(nodes),
            'options': {name: getattr(options, name) for name in SHAPING},
            'params_file_sha256': file_digest(params_file)}


def encode(message: dict) -> str:
    return json.dumps(message, sort_keys=True)


def decode(text: str) -> dict:
    """An announcement from its JSON; ValueError when it is not one."""
    message = json.loads(text)
    if not (isinstance(message, dict) and isinstance(message.get('part'), str)
            and isinstance(message.get('nodes'), list) and isinstance(message.get('options'),
                                                                        dict)):
        raise ValueError(f'not an announcement of a part: {text[:80]!r}')
    return message


def disagreements(mine: dict, theirs: dict) -> list:
    """Why the two parts do not make one graph, a sentence each; [] when they do."""
    problems = []
    both = sorted(set(mine['nodes']) & set(theirs['nodes']))
    if both:
        problems.append(f"both start {', '.join(both)}")
    for name in SHAPING:
        here, there = mine['options'].get(name), theirs['options'].get(name)
        if here != there:
            problems.append(f'{name}: {here!r} here, {there!r} there')
    if mine.get('params_file_sha256') != theirs.get('params_file_sha256'):
        problems.append('--params-file: not the same file content (or a file on one side only)')
    return problems
