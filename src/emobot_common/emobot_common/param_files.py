"""ROS 2 parameter files (`--params-file`), read and checked without ROS.

The form is ROS 2's: a mapping from node names to `{ros__parameters: {...}}`,
nested mappings naming dotted parameters (`walls: {door: {present: false}}` is
`walls.door.present`). A node name is fully qualified or relative (`selector`
is `/selector`) and may hold wildcards, as in rcl: `*` is one token of the name,
`**` any number of them (`/**` is every node).

rclpy takes whatever a file gives a node and quietly keeps what the node never
declares, so a misspelled name (`checkpoint_pth`, a section `selectr:`) would
change nothing without a word. Two checks close that:

- the runner, before it starts any node (check_file): the file can be read,
  has that form, every value is a ROS parameter value, and every section names
  at least one node of the run;
- each node, once it has declared its parameters (unknown_overrides, called by
  emobot_common.ros.spin.run_node): a value given to it by name (its own
  section, or `-p` on its command line) that it did not declare stops it.
  A key under a wildcard section is meant for the nodes that declare it, so a
  node that does not only notes it in its log.
"""
from dataclasses import dataclass
import re
from typing import Dict, List, Sequence

from emobot_common.files import read_yaml

PARAMETERS_KEY = 'ros__parameters'
_TOKEN = r'[A-Za-z0-9_~]+'
_SCALARS = (bool, int, float, str)


@dataclass(frozen=True)
class Section:
    """One node section of a parameter file: its name pattern and its (dotted) parameters."""
    source: str
    pattern: str
    parameters: Dict[str, object]

    @property
    def wildcard(self) -> bool:
        return '*' in self.pattern

    def matches(self, node_fqn: str) -> bool:
        return matches(self.pattern, node_fqn)


def matches(pattern: str, node_fqn: str) -> bool:
    """Whether a node-name key of a parameter file applies to the node `node_fqn`
    (e.g. '/selector')."""
    if not pattern.startswith('/'):
        pattern = '/' + pattern
    regex = ''
    for token in pattern.split('/')[1:]:
        if token == '**':
            regex += f'(?:/{_TOKEN})*'
        elif token == '*':
            regex += f'/{_TOKEN}'
        else:
            regex += '/' + re.escape(token)
    return re.fullmatch(regex, node_fqn) is not None


def _flatten(source, where, mapping, prefix, out):
    for key, value in mapping.items():
        if not isinstance(key, str) or not key:
            raise ValueError(f'{source}: {where}: parameter name {key!r} is not a string')
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            if not value:
                raise ValueError(
                    f'{source}: {where}.{name}: an empty mapping is no parameter value')
            _flatten(source, where, value, name + '.', out)
            continue
        _check_value(source, f'{where}.{name}', value)
        out[name] = value


def _check_value(source, where, value):
    if value is None:
        raise ValueError(f'{source}: {where}: no value (null is no ROS parameter value)')
    if isinstance(value, _SCALARS):
        return
    if isinstance(value, list):
        kinds = {bool if isinstance(v, bool) else float if isinstance(v, (int, float)) else type(v)
                 for v in value}
        if value and (len(kinds) != 1 or not kinds <= set(_SCALARS)):
            raise ValueError(f'{source}: {where}: a list parameter holds values of one type '
                             f'(bool, number or string), got {value!r}')
        return
    raise ValueError(f'{source}: {where}: {value!r} is no ROS parameter value')


def parse(doc, source: str) -> List[Section]:
    """The sections of a parsed parameter file; ValueError naming the file and the entry."""
    if not isinstance(doc, dict):
        raise ValueError(f'{source}: expected a mapping of node names, got {type(doc).__name__}')
    sections = []
    for pattern, body in doc.items():
        if not isinstance(pattern, str) or not pattern.strip('/'):
            raise ValueError(f'{source}: {pattern!r} is not a node name')
        if not isinstance(body, dict) or set(body) != {PARAMETERS_KEY}:
            keys = sorted(map(str, body)) if isinstance(body, dict) else type(body).__name__
            raise ValueError(
                f'{source}: {pattern}: expected exactly the key {PARAMETERS_KEY!r}, got {keys}')
        parameters = body[PARAMETERS_KEY]
        if not isinstance(parameters, dict):
            raise ValueError(f'{source}: {pattern}.{PARAMETERS_KEY}: expected a mapping of '
                             f'parameters, got {type(parameters).__name__}')
        flat = {}
        _flatten(source, f'{pattern}.{PARAMETERS_KEY}', parameters, '', flat)
        sections.append(Section(source, pattern, flat))
    return sections


def load(path: str) -> List[Section]:
    return parse(read_yaml(path, 'parameter file'), path)


def check_file(path: str, node_names: Sequence[str]) -> List[Section]:
    """A parameter file for a run of the nodes `node_names` (relative names, no namespace):
    readable, well-formed, and every section applies to one of them. ValueError otherwise."""
    sections = load(path)
    fqns = ['/' + name.lstrip('/') for name in node_names]
    for section in sections:
        if not any(section.matches(fqn) for fqn in fqns):
            raise ValueError(f'{path}: section {section.pattern!r} names no node of this run '
                             f'(the nodes are {", ".join(sorted(node_names))}, or /** for all)')
    return sections


def files_in_arguments(argv: Sequence[str]) -> List[str]:
    """The `--params-file F` arguments inside the `--ros-args` parts of a command line."""
    paths, inside, args = [], False, list(argv)
    for i, arg in enumerate(args):
        if arg == '--ros-args':
            inside = True
        elif arg == '--':
            inside = False
        elif inside and arg == '--params-file' and i + 1 < len(args):
            paths.append(args[i + 1])
    return paths


def unknown_overrides(node_fqn: str, overrides, declared, sections: Sequence[Section]):
    """(refused, ignored): the override names a node did not declare,
    split by where they came from.

    `refused` were given to this node by name (a section that names it without a
    wildcard, or `-p`); `ignored` only by wildcard sections, which are meant for
    the nodes that declare them. Each entry is (name, where).
    """
    refused, ignored = [], []
    for name in sorted(set(overrides) - set(declared)):
        origins = [s for s in sections if name in s.parameters and s.matches(node_fqn)]
        if not origins:
            refused.append((name, 'the command line (-p)'))
        elif any(not s.wildcard for s in origins):
            section = next(s for s in origins if not s.wildcard)
            refused.append((name, f'{section.source}, section {section.pattern!r}'))
        else:
            ignored.append(
                (name, ', '.join(f'{s.source}, section {s.pattern!r}' for s in origins)))
    return refused, ignored
