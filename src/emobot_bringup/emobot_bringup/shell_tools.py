"""`scripts/emobot topic|param|service`: the parts of the `ros2` CLI
a wheel install lacks, without rclpy.

The wheels of ROS 2 Jazzy bring rclpy but no `ros2` command, so a user of the
wheel install could not echo a topic, set a parameter or call a service of a
live run. shell_tools_node.py talks to the graph; this module is what it says
and reads: the command line, messages as the YAML `ros2 topic echo` prints,
messages filled from a YAML/JSON dict as `ros2 topic pub` takes them, parameter
values read from text as `ros2 param set` reads them, and the statistics of
`ros2 topic hz`. Options marked (emobot) are not ros2's; where a real `ros2`
command exists scripts/emobot hands over to it instead, and those are unknown
there.
"""
import argparse
import array
from collections import deque
import math
import re

import yaml

PRIMITIVE_FLOATS = ('float', 'double', 'float32', 'float64', 'long double')
PRIMITIVE_INTS = ('octet', 'char', 'byte', 'uint8', 'int8', 'uint16', 'int16', 'uint32', 'int32',
                  'uint64', 'int64')
_SEQUENCE = re.compile(r'^sequence<(?P<inner>[^,>]+)(?:, *\d+)?>$')
_ARRAY = re.compile(r'^(?P<inner>.+)\[(?P<size>\d+)\]$')
_BOUNDED_STRING = re.compile(r'^w?string<=\d+$')


# --- type names -------------------------------------------------------------------------------

def split_type(name: str, kind: str = 'msg') -> tuple:
    """'std_msgs/msg/Float32', 'std_msgs/Float32' or 'std_msgs.msg.Float32'
    -> ('std_msgs', 'msg', 'Float32')."""
    parts = [p for p in re.split(r'[/.]', name.strip()) if p]
    if len(parts) == 2:
        parts = [parts[0], kind, parts[1]]
    if len(parts) != 3 or parts[1] not in ('msg', 'srv', 'action') \
            or not all(re.fullmatch(r'[A-Za-z_][A-Za-z0-9_]*', p) for p in parts):
        raise ValueError(
            f"not a {kind} type name: {name!r} (expected e.g. 'std_msgs/{kind}/Float32')")
    return tuple(parts)


def type_name(cls) -> str:
    """The ROS name of a generated message or service class: 'std_msgs/msg/Float32'."""
    module = cls.__module__.split('.')
    return f'{module[0]}/{module[1]}/{cls.__name__}'


def element_type(field_type: str):
    """(inner type, is_collection) of a field type string of get_fields_and_field_types()."""
    match = _SEQUENCE.match(field_type)
    if match:
        return match.group('inner').strip(), True
    match = _ARRAY.match(field_type)
    if match:
        return match.group('inner').strip(), True
    return field_type, False


def is_message_type(field_type: str) -> bool:
    return '/' in field_type


# --- messages as YAML (ros2 topic echo) -------------------------------------------------------

def to_plain(value):
    """A message as nested dicts (in field order), lists and plain numbers and strings."""
    if hasattr(value, 'get_fields_and_field_types'):
        return {name: to_plain(getattr(value, name))
                for name in value.get_fields_and_field_types()}
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if isinstance(value, (list, tuple, array.array)) or type(value).__name__ == 'ndarray':
        return [to_plain(item) for item in value]
    if hasattr(value, 'item') and callable(value.item):         # a numpy scalar
        return value.item()
    return value


class _Dumper(yaml.SafeDumper):
    pass


def _represent_float(dumper, value):
    if math.isnan(value):
        text = '.nan'
    elif math.isinf(value):
        text = '.inf' if value > 0 else '-.inf'
    else:
        text = repr(value)
    return dumper.represent_scalar('tag:yaml.org,2002:float', text)


_Dumper.add_representer(float, _represent_float)


def format_yaml(value) -> str:
    """A plain value (to_plain) as block YAML, as `ros2 topic echo` prints it,
    without the '---'."""
    if not isinstance(value, (dict, list)):
        return (yaml.dump(value, Dumper=_Dumper, default_flow_style=False, width=1 << 16)
                .rstrip('\n').removesuffix('\n...'))
    return yaml.dump(value, Dumper=_Dumper, default_flow_style=False, sort_keys=False,
                     width=1 << 16).rstrip('\n')


def select_field(plain, path: str):
    """The part of a plain message that `--field a.b.c` names (list items by index: `ranges.3`)."""
    value = plain
    for part in [p for p in path.split('.') if p]:
        if isinstance(value, dict) and part in value:
            value = value[part]
        elif (isinstance(value, list) and part.lstrip('-').isdigit()
              and -len(value) <= int(part) < len(value)):
            value = value[int(part)]
        else:
            known = (', '.join(value) if isinstance(value, dict)
                     else f'an index below {len(value)}' if isinstance(value, list)
                     else 'nothing: it is a value')
            raise KeyError(f"no field '{part}' in '{path}' (there is {known})")
    return value


# --- messages from YAML (ros2 topic pub, ros2 service call) -----------------------------------

def parse_values(text) -> dict:
    """A YAML or JSON dict of field values ('' or None: no values)."""
    if text is None or not str(text).strip():
        return {}
    try:
        values = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ValueError(f'the values are not YAML: {exc}') from None
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise ValueError(f"the values must be a dict such as '{{data: 1.0}}', not {text!r}")
    return values


def _coerce(field: str, field_type: str, value):
    if field_type in PRIMITIVE_FLOATS:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"field '{field}' is {field_type}: {value!r} is not a number")
        return float(value)
    if field_type in PRIMITIVE_INTS:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"field '{field}' is {field_type}: {value!r} is not an integer")
        return value
    if field_type == 'boolean':
        if not isinstance(value, bool):
            raise ValueError(f"field '{field}' is boolean: {value!r} is not true or false")
        return value
    if field_type in ('string', 'wstring') or _BOUNDED_STRING.match(field_type):
        return value if isinstance(value, str) else str(value)
    raise ValueError(f"field '{field}': cannot set a value of type {field_type}")


def fill_message(msg, values: dict, load_type, prefix: str = ''):
    """Set the fields of `msg` from a dict; nested dicts fill nested messages.

    load_type('pkg/msg/Name') gives the class of a nested message (for lists of
    messages). An unknown field or a value of the wrong kind raises ValueError."""
    fields = msg.get_fields_and_field_types()
    for name, value in values.items():
        path = f'{prefix}{name}'
        if name not in fields:
            raise ValueError(
                f"no field '{path}' in {type_name(type(msg))} (its fields: {', '.join(fields)})")
        inner, collection = element_type(fields[name])
        if collection:
            if not isinstance(value, list):
                raise ValueError(f"field '{path}' is {fields[name]}: give a list, not {value!r}")
            if is_message_type(inner):
                cls = load_type(_full_name(inner))
                items = []
                for index, item in enumerate(value):
                    if not isinstance(item, dict):
                        raise ValueError(
                            f"field '{path}.{index}' is {inner}: give a dict, not {item!r}")
                    items.append(fill_message(cls(), item, load_type, f'{path}.{index}.'))
                value = items
            elif inner in ('octet', 'byte'):
                value = [bytes([_coerce(path, 'uint8', item)]) for item in value]
            else:
                value = [_coerce(path, inner, item) for item in value]
        elif is_message_type(inner):
            if not isinstance(value, dict):
                raise ValueError(f"field '{path}' is {inner}: give a dict, not {value!r}")
            fill_message(getattr(msg, name), value, load_type, f'{path}.')
            continue
        else:
            value = _coerce(path, inner, value)
        try:
            setattr(msg, name, value)
        except (AssertionError, TypeError, ValueError) as exc:
            raise ValueError(
                f"field '{path}': {value!r} does not fit {fields[name]} ({exc})") from None
    return msg


def _full_name(field_type: str) -> str:
    parts = field_type.split('/')
    return '/'.join([parts[0], 'msg', parts[-1]]) if len(parts) == 2 else field_type


# --- parameters (ros2 param) ------------------------------------------------------------------

PARAMETER_KINDS = {1: 'bool', 2: 'integer', 3: 'double', 4: 'string', 5: 'byte_array',
                   6: 'bool_array', 7: 'integer_array', 8: 'double_array', 9: 'string_array'}
"""rcl_interfaces/msg/ParameterType's numbers (0 is NOT_SET)
and the field of ParameterValue they use."""
KIND_NUMBERS = {kind: number for number, kind in PARAMETER_KINDS.items()}


def parameter_value(text: str) -> tuple:
    """(kind, value) of a parameter value given as text, read as YAML as `ros2 param set` reads it:
    'true' a bool, '3' an integer, '0.5' a double, '[0.0, -0.4, 0]' a double array,
    anything else a string."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        value = text
    if isinstance(value, bool):
        return 'bool', value
    if isinstance(value, int):
        return 'integer', value
    if isinstance(value, float):
        return 'double', value
    if isinstance(value, list) and value:
        if all(isinstance(item, bool) for item in value):
            return 'bool_array', value
        if all(isinstance(item, int) and not isinstance(item, bool) for item in value):
            return 'integer_array', value
        if all(isinstance(item, (int, float)) and not isinstance(item, bool) for item in value):
            return 'double_array', [float(item) for item in value]
        if all(isinstance(item, str) for item in value):
            return 'string_array', value
        raise ValueError(f'an array parameter holds values of one kind, not {text!r}')
    if value is None or isinstance(value, (list, dict)):
        if isinstance(value, list):
            raise ValueError('an empty array has no type: give at least one element')
        if isinstance(value, dict):
            raise ValueError(f'a parameter cannot be a dict: {text!r}')
    return 'string', text


def describe_parameter(kind: str, value) -> str:
    """What `ros2 param get` prints: 'Double value is: 0.5'."""
    if kind is None:
        return 'Parameter not set.'
    words = kind.replace('_', ' ')
    if kind.endswith('_array'):
        value = list(value)
    return f'{words[0].upper()}{words[1:]} value is: {value}'


# --- rates (ros2 topic hz) --------------------------------------------------------------------

class RateWindow:
    """The arrival times of the last `window` messages and their rate."""

    def __init__(self, window: int = 10000):
        self.times = deque(maxlen=window + 1)

    def add(self, t: float) -> None:
        self.times.append(t)

    def stats(self):
        """(rate per s, min, max, std dev of the intervals, intervals)
        or None before two messages."""
        if len(self.times) < 2:
            return None
        times = list(self.times)
        intervals = [b - a for a, b in zip(times, times[1:])]
        mean = (times[-1] - times[0]) / len(intervals)
        std = math.sqrt(sum((d - mean) ** 2 for d in intervals) / len(intervals))
        return ((1.0 / mean if mean > 0 else math.inf), min(intervals), max(intervals), std,
                len(intervals))


def format_rate(stats) -> str:
    if stats is None:
        return 'no new messages'
    rate, low, high, std, count = stats
    return (f'average rate: {rate:.3f}\n\tmin: {low:.3f}s max: {high:.3f}s std dev: {std:.5f}s '
            f'window: {count + 1}')


# --- QoS (ros2 topic echo adapts to the publishers) -------------------------------------------

def subscription_qos(publishers) -> tuple:
    """(reliable, transient_local) of a subscription that hears every publisher:
    [(reliable, transient_local)].

    Reliable only if every publisher is (a reliable reader does not match a best-effort writer),
    transient local only if every publisher is (then it receives what they kept)."""
    publishers = list(publishers)
    if not publishers:
        return True, False
    return all(r for r, _ in publishers), all(t for _, t in publishers)


# --- command line -----------------------------------------------------------------------------

EPILOG = ("The tools join the newest live run of this machine (scripts/emobot run), as "
          "`scripts/emobot exec` does, unless --domain-id N is given (anywhere on the line) or "
          "ROS_DOMAIN_ID is set. Where a `ros2` command exists (a full ROS 2 Jazzy install) "
          "scripts/emobot hands over to it instead (`ros2 topic ...`), which does not know the "
          "options marked (emobot).")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='scripts/emobot', epilog=EPILOG,
                                     description='Small ros2 topic, param and service tools '
                                                 'for the wheel install.')
    verbs = parser.add_subparsers(dest='verb', required=True, metavar='{topic,param,service}')

    topic = verbs.add_parser('topic', help='list, echo, measure and publish topics', epilog=EPILOG)
    topics = topic.add_subparsers(dest='command', required=True, metavar='{list,echo,hz,pub}')
    listing = topics.add_parser('list', epilog=EPILOG, help='the topics of the graph')
    listing.add_argument('-t', '--show-types', action='store_true', help='with their types')
    _spin_time(listing)
    echo = topics.add_parser('echo', epilog=EPILOG, help='print the messages of a topic as YAML')
    echo.add_argument('topic_name')
    echo.add_argument('message_type', nargs='?',
                      help="e.g. std_msgs/msg/Float32 (default: the publishers' type)")
    echo.add_argument('--once', action='store_true', help='print one message and exit')
    echo.add_argument('--field', default=None,
                      help="print only this field, e.g. 'data' or 'header.stamp.sec'")
    echo.add_argument('--timeout', type=float, default=None,
                      help='(emobot) give up after this many seconds without a message (exit 1)')
    hz = topics.add_parser('hz', epilog=EPILOG, help='the rate of a topic, once a second')
    hz.add_argument('topic_name')
    hz.add_argument('message_type', nargs='?')
    hz.add_argument('--window', '-w', type=int, default=10000,
                    help='messages the rate is taken over')
    hz.add_argument('--duration', type=float, default=None,
                    help='(emobot) stop after this many seconds')
    pub = topics.add_parser('pub', epilog=EPILOG, help='publish a message')
    pub.add_argument('topic_name')
    pub.add_argument('message_type', help='e.g. std_msgs/msg/Float32')
    pub.add_argument('values', nargs='?', default='',
                     help="YAML or JSON dict of field values, e.g. '{data: 1.0}'")
    pub.add_argument('--once', '-1', action='store_true', help='publish one message and exit')
    pub.add_argument('--rate', '-r', type=float, default=1.0, help='messages a second (default 1)')
    pub.add_argument('--times', '-t', type=int, default=0,
                     help='publish this many and exit (0: until Ctrl-C)')
    pub.add_argument('--wait-matching-subscriptions', '-w', type=int, default=None,
                     help='wait for this many subscriptions first (default 1 with --once, else 0)')
    pub.add_argument('--max-wait-time-secs', type=float, default=10.0,
                     help='wait at most this long for them, then publish anyway (default 10)')

    param = verbs.add_parser('param', help="get and set a node's parameters", epilog=EPILOG)
    params = param.add_subparsers(dest='command', required=True, metavar='{list,get,set}')
    plist = params.add_parser('list', epilog=EPILOG,
                              help="the parameters of a node (or of every node)")
    plist.add_argument('node_name', nargs='?')
    _spin_time(plist)
    get = params.add_parser('get', epilog=EPILOG, help='print a parameter')
    get.add_argument('node_name')
    get.add_argument('parameter_name')
    put = params.add_parser(
        'set', epilog=EPILOG,
        help="set a parameter (its value read as YAML: 0.5, true, '[0.0, -0.4, 0.0]')")
    put.add_argument('node_name')
    put.add_argument('parameter_name')
    put.add_argument('value')
    for sub in (get, put):
        _timeout(sub)
    _timeout(plist)

    service = verbs.add_parser('service', help='list and call services', epilog=EPILOG)
    services = service.add_subparsers(dest='command', required=True, metavar='{list,call}')
    slist = services.add_parser('list', epilog=EPILOG, help='the services of the graph')
    slist.add_argument('-t', '--show-types', action='store_true')
    _spin_time(slist)
    call = services.add_parser(
        'call', epilog=EPILOG,
        help="call a service, e.g. 'service call /selector/save std_srvs/srv/Trigger'")
    call.add_argument('service_name')
    call.add_argument('service_type', nargs='?',
                      help="e.g. std_srvs/srv/Trigger ((emobot) default: the server's)")
    call.add_argument('values', nargs='?', default='',
                      help='YAML or JSON dict of the request fields')
    _timeout(call)
    return parser


def _spin_time(parser):
    parser.add_argument('--spin-time', type=float, default=2.0,
                        help='seconds to listen for the graph before answering (default 2)')


def _timeout(parser):
    parser.add_argument('--timeout', type=float, default=10.0,
                        help='(emobot) seconds to wait for the node or service (default 10)')


def parse_args(argv):
    args = build_parser().parse_args(argv)
    if args.verb == 'service' and args.command == 'call' and args.service_type is not None \
            and not looks_like_type(args.service_type):
        if args.values:
            build_parser().error(f'not a service type: {args.service_type!r}')
        args.service_type, args.values = None, args.service_type       # `call NAME '{...}'`
    if (args.verb == 'topic' and args.command == 'pub'
            and not (args.rate > 0 and math.isfinite(args.rate))):
        build_parser().error('--rate must be a finite number > 0')
    return args


def looks_like_type(text: str) -> bool:
    try:
        split_type(text, 'srv')
        return True
    except ValueError:
        return False


def node_name(text: str) -> str:
    """A node's fully qualified name: 'sim' -> '/sim'."""
    return text if text.startswith('/') else '/' + text
