"""The graph's topics as raw serialized messages: what the recorder and the Foxglove bridge share.

Both find the topics by looking at the graph (a topic counts once it has a
publisher), subscribe with the QoS rosbag2 would choose for its publishers
(qos.recording_qos: transient local where every publisher is latched, so a
latched sample published earlier still arrives), and take each message as the
CDR bytes DDS delivered (``raw=True``): nothing is deserialised on the way.
"""
from dataclasses import dataclass
import importlib

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from emobot_bag import qos as qos_core


class TypeNotLoadable(LookupError):
    """A message type whose Python class cannot be imported (package not installed, bad name)."""


@dataclass(frozen=True)
class PublishedTopic:
    name: str
    types: tuple  # the publishers' types, sorted: more than one and the topic cannot be taken raw
    qos: dict     # {'reliability', 'durability'} to subscribe with (qos.recording_qos)
    publishers: int


def offered(endpoint) -> dict:
    """An rclpy endpoint's QoS in rosbag2's form (qos.profile)."""
    profile = endpoint.qos_profile
    return qos_core.profile(
        history=profile.history.name.lower(), depth=profile.depth,
        reliability=profile.reliability.name.lower(), durability=profile.durability.name.lower(),
        deadline=qos_core.duration(profile.deadline.nanoseconds),
        lifespan=qos_core.duration(profile.lifespan.nanoseconds),
        liveliness=profile.liveliness.name.lower(),
        liveliness_lease_duration=qos_core.duration(profile.liveliness_lease_duration.nanoseconds),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions)


def published_topics(node, wanted=lambda name: True):
    """The wanted topics of the graph that have a publisher, as PublishedTopic."""
    for name, _ in node.get_topic_names_and_types():
        if not wanted(name):
            continue
        endpoints = node.get_publishers_info_by_topic(name)
        if not endpoints:
            continue
        # The publishers' types: the graph's list also holds those of subscriptions (ours too).
        yield PublishedTopic(name, tuple(sorted({e.topic_type for e in endpoints})),
                             qos_core.recording_qos(offered(e) for e in endpoints), len(endpoints))


def message_class(type_name: str):
    """The Python class of 'pkg/msg/Type'; TypeNotLoadable naming why not."""
    try:
        package, namespace, name = type_name.split('/')
        return getattr(importlib.import_module(f'{package}.{namespace}'), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise TypeNotLoadable(f'type {type_name} cannot be loaded ({exc})') from None


def raw_subscription(node, name: str, type_name: str, chosen: dict, depth: int, callback):
    """Subscribe to a topic's serialized messages: callback(data: bytes, info: dict)."""
    profile = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                         reliability=ReliabilityPolicy[chosen['reliability'].upper()],
                         durability=DurabilityPolicy[chosen['durability'].upper()])
    return node.create_subscription(message_class(type_name), name, callback, profile, raw=True)
