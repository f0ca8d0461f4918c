"""QoS profiles as rosbag2 (metadata version 9, Jazzy) writes them, and the QoS to record with.

A profile here is a plain dict with the keys of rosbag2's YAML (policies as lower
case names, durations as {sec, nsec}), so this module needs no rclpy; the node
converts rclpy's QoSProfile of each publisher endpoint into one.
"""
import yaml

INFINITE = {'sec': 9223372036, 'nsec': 854775807}   # RMW_DURATION_INFINITE, as rosbag2 writes it

_POLICIES = {
    'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
    'reliability': ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available'),
    'liveliness': ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic', 'unknown',
                   'best_available'),
}
_DURATIONS = ('deadline', 'lifespan', 'liveliness_lease_duration')
KEYS = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan', 'liveliness',
        'liveliness_lease_duration', 'avoid_ros_namespace_conventions')


def duration(nanoseconds: int) -> dict:
    if nanoseconds < 0 or nanoseconds >= 9223372036854775807:
        return dict(INFINITE)
    return {'sec': nanoseconds // 1_000_000_000, 'nsec': nanoseconds % 1_000_000_000}


def profile(history='unknown', depth=0, reliability='reliable', durability='volatile',
            deadline=None, lifespan=None, liveliness='automatic', liveliness_lease_duration=None,
            avoid_ros_namespace_conventions=False) -> dict:
    """One offered profile in rosbag2's form; unknown policy names raise ValueError."""
    result = {'history': history, 'depth': int(depth), 'reliability': reliability,
              'durability': durability,
              'deadline': dict(deadline or INFINITE), 'lifespan': dict(lifespan or INFINITE),
              'liveliness': liveliness,
              'liveliness_lease_duration': dict(liveliness_lease_duration or INFINITE),
              'avoid_ros_namespace_conventions': bool(avoid_ros_namespace_conventions)}
    for key, names in _POLICIES.items():
        if result[key] not in names:
            raise ValueError(f'QoS {key} {result[key]!r}: must be one of {list(names)}')
    for key in _DURATIONS:
        if set(result[key]) != {'sec', 'nsec'}:
            raise ValueError(f'QoS {key} {result[key]!r}: must be {{sec, nsec}}')
    return result


def to_yaml(profiles) -> str:
    """The string rosbag2 stores in a channel's ``offered_qos_profiles`` metadata."""
    return yaml.safe_dump([dict(p) for p in profiles], sort_keys=False, default_flow_style=False)


def recording_qos(offered) -> dict:
    """Reliability and durability to subscribe with, adapted to the publishers as rosbag2 does.

    Reliable unless some publisher is best effort (a reliable reader would not match it);
    transient local only when every publisher is, so that a latched sample published
    before the recorder started (the selected behaviour, the matrix layout) is still
    delivered, while volatile publishers still match.
    """
    offered = list(offered)
    reliable = all(p['reliability'] != 'best_effort' for p in offered)
    latched = bool(offered) and all(p['durability'] == 'transient_local' for p in offered)
    return {'reliability': 'reliable' if reliable else 'best_effort',
            'durability': 'transient_local' if latched else 'volatile'}
