"""Publishes the scripted run of scenario.py as real ROS 2 messages (a child process of the tests).

Waits until every publisher has a subscriber (the recorder), publishes tick after
tick (paced by a short spin, as a simulator would be), waits until the readers
acknowledged everything, then prints 'DONE' and stays alive until stdin closes (so
latched samples stay offered).
"""
import argparse
import os
import sys
import time

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Twist, TwistStamped
from nav_msgs.msg import Odometry
import rclpy
from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Illuminance, Range
from std_msgs.msg import Bool, Float32, Float32MultiArray, MultiArrayDimension, String
from visualization_msgs.msg import Marker, MarkerArray

from emobot_common.ros.convert import internal_values_msg, selection_msg, virtual_sensors_msg
from emobot_common.ros.qos import LATCHED_PUB, PIPELINE, SENSOR_PUB
from emobot_interfaces.msg import Contacts, InternalValues, Selection, VirtualSensors

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scenario  # noqa: E402


def to_time(t):
    sec = int(t)
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--ticks', type=int, required=True)
    parser.add_argument('--twist', action='store_true',
                        help='cmd_vel as plain Twist (default TwistStamped)')
    parser.add_argument('--require', action='append', default=[], metavar='TOPIC=N',
                        help='wait for N subscribers on TOPIC (default 1 on every topic)')
    args = parser.parse_args()
    required = {name: int(n) for name, n in (r.split('=') for r in args.require)}
    ticks = args.ticks
    rclpy.init()
    node = rclpy.create_node('scenario_publisher')
    pubs = {}

    def pub(name, msg_type, qos):
        pubs[name] = node.create_publisher(msg_type, name, qos)
        return pubs[name]

    clock = pub('/clock', Clock, SENSOR_PUB)
    odom = pub('odom', Odometry, SENSOR_PUB)
    truth = pub('ground_truth/odom', Odometry, SENSOR_PUB)
    light = pub('light/right', Illuminance, SENSOR_PUB)
    ranges = [pub(t, Range, SENSOR_PUB) for t in scenario.IR_TOPICS]
    contacts = pub('contacts', Contacts, SENSOR_PUB)
    cmd = pub('cmd_vel', Twist if args.twist else TwistStamped, PIPELINE)
    food = pub('virtual/food', Bool, PIPELINE)
    home = pub('virtual/home', Bool, PIPELINE)
    virtual = pub('virtual/state', VirtualSensors, PIPELINE)
    ivs = pub('ivs/state', InternalValues, PIPELINE)
    hunger = pub('ivs/hunger', Float32, PIPELINE)
    selection = pub('selection', Selection, PIPELINE)
    behaviour = pub('behaviour', String, LATCHED_PUB)
    matrix = pub('selector/matrix', Float32MultiArray, PIPELINE)
    matrix_info = pub('selector/matrix_info', String, LATCHED_PUB)
    markers = pub('arena/markers', MarkerArray, LATCHED_PUB)

    while any(p.get_subscription_count() < required.get(p.topic_name, 1) for p in pubs.values()):
        rclpy.spin_once(node, timeout_sec=0.05)
    # Our side seeing the reader does not mean the reader has matched us yet: a volatile
    # sample sent in between is lost (seen on a loaded machine: the first 6 ticks). Give the
    # other side of discovery time to finish, as the simulator's start_delay does.
    settle = time.monotonic() + 2.0
    while time.monotonic() < settle:
        rclpy.spin_once(node, timeout_sec=0.05)

    outline = Marker()
    outline.header.frame_id = 'world'
    outline.ns, outline.id, outline.type = 'walls', 0, Marker.LINE_STRIP
    outline.scale.x = 0.02
    outline.color.a = 1.0
    outline.points = [Point(x=x, y=y) for x, y in scenario.ARENA]
    markers.publish(MarkerArray(markers=[outline]))
    matrix_info.publish(String(data=scenario.matrix_info_json()))
    layout = Float32MultiArray()
    layout.layout.dim = [MultiArrayDimension(label='box', size=len(scenario.MATRIX),
                                             stride=len(scenario.MATRIX) * 2),
                         MultiArrayDimension(label='behaviour', size=2, stride=2)]
    layout.data = [v for row in scenario.MATRIX for v in row]
    matrix.publish(layout)

    behaviours = scenario.MATRIX_INFO['behaviours']
    for k in range(ticks):
        t = scenario.stamp(k)
        stamp = to_time(t)
        clock.publish(Clock(clock=stamp))
        x, y = scenario.position(k, ticks)
        for publisher, frame in ((odom, 'odom'), (truth, 'world')):
            msg = Odometry()
            msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame, 'base_link'
            msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
            msg.pose.pose.orientation.w = 1.0
            publisher.publish(msg)
        lux = Illuminance(illuminance=100.0 + k)
        lux.header.stamp = stamp
        light.publish(lux)
        for publisher in ranges:
            reading = Range(radiation_type=Range.INFRARED, min_range=0.1, max_range=0.8,
                            range=float(k))   # the tick number, so a test can check the order
            reading.header.stamp = stamp
            publisher.publish(reading)
        touching = Contacts(count=scenario.contacts(k), in_contact=k in scenario.CONTACT_TICKS)
        touching.header.stamp = stamp
        contacts.publish(touching)
        is_food = scenario.in_any(k, scenario.FOOD_TICKS)
        is_home = scenario.in_any(k, scenario.HOME_TICKS)
        food.publish(Bool(data=is_food))
        home.publish(Bool(data=is_home))
        virtual.publish(virtual_sensors_msg(t, dict(
            active=True, food=is_food, home=is_home, distraction=False, active_level=1.0,
            food_level=float(is_food), home_level=float(is_home), distraction_level=0.0)))
        values = dict(scenario.DRIVES, **scenario.EMOTIONS)
        ivs.publish(internal_values_msg(t, 'emobot', list(values), list(values.values())))
        hunger.publish(Float32(data=scenario.DRIVES['hunger']))
        active = scenario.behaviour(k, ticks)
        if k == 0 or active != scenario.behaviour(k - 1, ticks):
            behaviour.publish(String(data=active))
        selection.publish(
            selection_msg(t, behaviours, [float(b == active) for b in behaviours], active))
        twist = Twist()
        twist.linear.x = scenario.SPEED
        if not args.twist:
            stamped = TwistStamped(twist=twist)
            stamped.header.stamp = stamp
            cmd.publish(stamped)
        else:
            cmd.publish(twist)
        rclpy.spin_once(node, timeout_sec=0.002)

    acked = all(p.wait_for_all_acked(Duration(seconds=20.0)) for p in pubs.values())
    print('DONE' if acked else 'NOT ACKED', flush=True)
    sys.stdin.read()
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
