"""`scripts/emobot topic|param|service`: the graph side of the shell tools
(the rest is shell_tools.py).

One short-lived rclpy node, `emobot_shell`, on the domain scripts/emobot chose
(the newest live run's, or --domain-id); it waits for what it needs (a
publisher, a node's parameter services, a service) and answers as `ros2` does.
Exit codes: 0 done, 1 what was asked for failed or did not appear in time, 2 a
bad command line.
"""
import importlib
import os
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from emobot_bringup import shell_tools
from emobot_bringup.shell_tools import (
    KIND_NUMBERS,
    PARAMETER_KINDS,
    RateWindow,
    fill_message,
    format_rate,
    format_yaml,
    node_name,
    parse_values,
    select_field,
    split_type,
    to_plain,
    type_name,
)


class Failure(Exception):
    """What was asked for failed: the message is printed, the exit code is 1."""


def load_type(name: str, kind: str = 'msg'):
    package, sub, cls = split_type(name, kind)
    try:
        return getattr(importlib.import_module(f'{package}.{sub}'), cls)
    except (ImportError, AttributeError):
        raise Failure(f'unknown type {package}/{sub}/{cls} '
                      '(is its package installed and sourced?)') from None


class Shell:
    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node('emobot_shell', context=self.context, start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        if self.context.ok():
            rclpy.shutdown(context=self.context)

    def spin_for(self, seconds: float):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.05, max(0.0, deadline - time.monotonic())))

    def spin_until(self, condition, timeout=None) -> bool:
        deadline = None if timeout is None else time.monotonic() + timeout
        while not condition():
            if deadline is not None and time.monotonic() >= deadline:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def resolve(self, name: str) -> str:
        return self.node.resolve_topic_name(name)

    # --- topics ---

    def topic_type(self, topic: str, given, timeout=None):
        if given:
            return load_type(given)
        found = []

        def appeared():
            found[:] = [types for name, types in self.node.get_topic_names_and_types()
                        if name == topic]
            return bool(found)
        warned = False
        while not self.spin_until(appeared, timeout=5.0 if timeout is None else timeout):
            if timeout is not None:
                raise Failure(
                    f'topic {topic} does not appear to be published (waited {timeout:g} s)')
            if not warned:
                print(f'topic {topic} does not appear to be published yet; waiting',
                      file=sys.stderr)
                warned = True
        if len(found[0]) != 1:
            raise Failure(
                f"topic {topic} has more than one type ({', '.join(found[0])}): give the type")
        return load_type(found[0][0])

    def subscription_qos(self, topic: str) -> QoSProfile:
        infos = self.node.get_publishers_info_by_topic(topic)
        reliable, latched = shell_tools.subscription_qos(
            (info.qos_profile.reliability == ReliabilityPolicy.RELIABLE,
             info.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL) for info in infos)
        return QoSProfile(
            depth=10,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)

    def topic_list(self, args):
        self.spin_for(args.spin_time)
        for name, types in sorted(self.node.get_topic_names_and_types()):
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)

    def topic_echo(self, args):
        topic = self.resolve(args.topic_name)
        cls = self.topic_type(topic, args.message_type, args.timeout)
        received = []

        def on_message(msg):
            plain = to_plain(msg)
            if args.field:
                try:
                    plain = select_field(plain, args.field)
                except KeyError as exc:
                    raise Failure(str(exc.args[0])) from None
            print(format_yaml(plain), '---', sep='\n', flush=True)
            received.append(True)
        self.node.create_subscription(cls, topic, on_message, self.subscription_qos(topic))
        while True:
            count = len(received)
            if not self.spin_until(lambda: len(received) > count, timeout=args.timeout):
                raise Failure(f'no message on {topic} within {args.timeout:g} s')
            if args.once:
                return

    def topic_hz(self, args):
        topic = self.resolve(args.topic_name)
        cls = self.topic_type(topic, args.message_type)
        window = RateWindow(args.window)
        self.node.create_subscription(cls, topic, lambda _raw: window.add(time.monotonic()),
                                      self.subscription_qos(topic), raw=True)
        end = None if args.duration is None else time.monotonic() + args.duration
        while end is None or time.monotonic() < end:
            self.spin_for(1.0 if end is None else max(0.0, min(1.0, end - time.monotonic())))
            print(format_rate(window.stats()), flush=True)

    def topic_pub(self, args):
        cls = load_type(args.message_type)
        try:
            msg = fill_message(cls(), parse_values(args.values), load_type)
        except ValueError as exc:
            raise Failure(str(exc)) from None
        topic = self.resolve(args.topic_name)
        publisher = self.node.create_publisher(
            cls, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        wanted = args.wait_matching_subscriptions
        wanted = (1 if args.once else 0) if wanted is None else wanted
        wait = args.max_wait_time_secs
        if wanted and not self.spin_until(lambda: publisher.get_subscription_count() >= wanted,
                                          timeout=wait):
            print(f'waited {wait:g} s for {wanted} subscription(s) of {topic}: publishing anyway',
                  file=sys.stderr)
        times = 1 if args.once else args.times
        sent = 0
        while not times or sent < times:
            publisher.publish(msg)
            sent += 1
            print(f'publishing #{sent}: {msg}', flush=True)
            if times and sent >= times:
                break
            self.spin_for(1.0 / args.rate)
        publisher.wait_for_all_acked(Duration(seconds=5.0))

    # --- parameters ---

    def _client(self, srv_type, name: str, timeout: float):
        client = self.node.create_client(srv_type, name)
        if not self.spin_until(client.service_is_ready, timeout=timeout):
            raise Failure(
                f'no service {name} within {timeout:g} s (is the node running, on this domain?)')
        return client

    def _call(self, client, request, timeout: float):
        future = client.call_async(request)
        if not self.spin_until(future.done, timeout=timeout):
            raise Failure(f'{client.srv_name} did not answer within {timeout:g} s')
        return future.result()

    def param_list(self, args):
        from rcl_interfaces.srv import ListParameters
        if args.node_name:
            nodes = [node_name(args.node_name)]
        else:
            self.spin_for(args.spin_time)
            nodes = sorted(f"{ns.rstrip('/')}/{name}"
                           for name, ns in self.node.get_node_names_and_namespaces()
                           if name != self.node.get_name())
        for name in nodes:
            try:
                client = self._client(ListParameters, f'{name}/list_parameters',
                                      args.timeout if args.node_name else 1.0)
            except Failure:
                if args.node_name:
                    raise
                continue
            result = self._call(client, ListParameters.Request(), args.timeout)
            print(f'{name}:')
            for parameter in sorted(result.result.names):
                print(f'  {parameter}')

    def param_get(self, args):
        from rcl_interfaces.srv import GetParameters
        name = node_name(args.node_name)
        client = self._client(GetParameters, f'{name}/get_parameters', args.timeout)
        result = self._call(client, GetParameters.Request(names=[args.parameter_name]),
                            args.timeout)
        value = result.values[0] if result.values else None
        kind = PARAMETER_KINDS.get(value.type) if value is not None else None
        if kind is None:
            raise Failure(f'Parameter not set: {name} has no parameter {args.parameter_name!r}')
        print(shell_tools.describe_parameter(kind, getattr(value, f'{kind}_value')))

    def param_set(self, args):
        from rcl_interfaces.msg import Parameter, ParameterValue
        from rcl_interfaces.srv import SetParameters
        try:
            kind, value = shell_tools.parameter_value(args.value)
        except ValueError as exc:
            raise Failure(str(exc)) from None
        parameter_value = ParameterValue(type=KIND_NUMBERS[kind])
        setattr(parameter_value, f'{kind}_value', value)
        name = node_name(args.node_name)
        client = self._client(SetParameters, f'{name}/set_parameters', args.timeout)
        request = SetParameters.Request(
            parameters=[Parameter(name=args.parameter_name, value=parameter_value)])
        result = self._call(client, request, args.timeout).results[0]
        if not result.successful:
            raise Failure(f'Setting parameter failed: {result.reason}' if result.reason
                          else 'Setting parameter failed')
        print('Set parameter successful')

    # --- services ---

    def service_list(self, args):
        self.spin_for(args.spin_time)
        for name, types in sorted(self.node.get_service_names_and_types()):
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)

    def service_call(self, args):
        service = self.node.resolve_service_name(args.service_name) \
            if hasattr(self.node, 'resolve_service_name') else self.resolve(args.service_name)
        if args.service_type:
            srv = load_type(args.service_type, 'srv')
        else:
            found = []

            def appeared():
                found[:] = [types for name, types in self.node.get_service_names_and_types()
                            if name == service]
                return bool(found)
            if not self.spin_until(appeared, timeout=args.timeout):
                raise Failure(f'no service {service} within {args.timeout:g} s '
                              '(is the node running, on this domain?)')
            srv = load_type(found[0][0], 'srv')
        try:
            request = fill_message(srv.Request(), parse_values(args.values), load_type)
        except ValueError as exc:
            raise Failure(str(exc)) from None
        client = self._client(srv, service, args.timeout)
        print(f'requester: making request: {type_name(srv)}\n{format_yaml(to_plain(request))}\n',
              flush=True)
        response = self._call(client, request, args.timeout)
        print(f'response:\n{format_yaml(to_plain(response))}', flush=True)


def main(argv=None) -> int:
    args = shell_tools.parse_args(sys.argv[1:] if argv is None else argv)
    shell = None
    try:
        shell = Shell()
        getattr(shell, f'{args.verb}_{args.command}')(args)
        return 0
    except Failure as exc:
        print(f'emobot {args.verb} {args.command}: {exc}', file=sys.stderr)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except BrokenPipeError:                 # `... | head`: the reader is gone
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        if shell is not None:
            shell.close()


if __name__ == '__main__':
    sys.exit(main())
