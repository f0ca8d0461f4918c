"""visualization_msgs/MarkerArray of the arena and the robot, for Foxglove or RViz.

Every array starts with DELETEALL and then holds the whole scene (the floor, walls as they
stand now, food lights, home, robot footprint, infrared beams), so the latest
message alone, as a late subscriber of the latched topic gets it, is a complete
picture, and a removed wall disappears. Message types only, no rclpy.
"""
import math

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from emobot_common.contract import FRAME_WORLD

FLOOR = ColorRGBA(r=0.85, g=0.85, b=0.8, a=1.0)
WALL = ColorRGBA(r=0.55, g=0.4, b=0.25, a=1.0)
LIGHT = ColorRGBA(r=1.0, g=0.9, b=0.2, a=1.0)
HOME = ColorRGBA(r=0.3, g=0.6, b=1.0, a=0.5)
ROBOT = ColorRGBA(r=0.1, g=0.8, b=0.2, a=1.0)
BEAM_HIT = ColorRGBA(r=1.0, g=0.2, b=0.2, a=0.8)
BEAM_FREE = ColorRGBA(r=0.6, g=0.6, b=0.6, a=0.3)
WALL_HEIGHT = 0.3


def _marker(stamp, ns, ident, kind, color):
    m = Marker()
    m.header.stamp = stamp
    m.header.frame_id = FRAME_WORLD
    m.ns, m.id, m.type, m.action = ns, ident, kind, Marker.ADD
    m.color = color
    m.pose.orientation.w = 1.0
    return m


def _p(x, y, z=0.0):
    return Point(x=float(x), y=float(y), z=float(z))


def arena_markers(stamp, walls, world) -> list:
    """The floor, walls (one line strip each, as thick as the wall), food lights,
    the home ellipse."""
    floor = _marker(stamp, 'floor', 0, Marker.CUBE, FLOOR)
    floor.pose.position = _p(world.size[0] / 2, world.size[1] / 2, -0.001)
    floor.scale.x, floor.scale.y, floor.scale.z = world.size[0], world.size[1], 0.002
    out = [floor]
    for i, wall in enumerate(walls):
        m = _marker(stamp, 'walls', i, Marker.LINE_STRIP, WALL)
        m.scale.x = wall.thickness
        pts = list(wall.points) + ([wall.points[0]] if wall.closed else [])
        m.points = [_p(x, y, WALL_HEIGHT / 2) for x, y in pts]
        m.text = wall.id
        out.append(m)
    for i, light in enumerate(world.lights):
        m = _marker(stamp, 'lights', i, Marker.CUBE, LIGHT)
        m.pose.position = _p(light.x, light.y, 0.15)
        m.pose.orientation.z, m.pose.orientation.w = (math.sin(light.facing / 2),
                                                      math.cos(light.facing / 2))
        m.scale.x, m.scale.y, m.scale.z = 0.03, 0.12, 0.08
        m.text = light.id
        out.append(m)
    home = world.home
    m = _marker(stamp, 'home', 0, Marker.CYLINDER, HOME)
    m.pose.position = _p(home.x, home.y, 0.001)
    m.pose.orientation.z, m.pose.orientation.w = math.sin(home.angle / 2), math.cos(home.angle / 2)
    m.scale.x, m.scale.y, m.scale.z = 2 * home.rx, 2 * home.ry, 0.002
    out.append(m)
    return out


def robot_markers(stamp, robot, pose, ranges) -> list:
    """The footprint and one line per infrared beam, to its reading (red) or max range (grey)."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)

    def world(px, py):
        return x + c * px - s * py, y + s * px + c * py
    foot = _marker(stamp, 'robot', 0, Marker.LINE_STRIP, ROBOT)
    foot.scale.x = 0.01
    hl, hw = robot.length / 2, robot.width / 2
    corners = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw), (hl, hw), (hl + 0.05, 0.0), (hl, -hw)]
    foot.points = [_p(*world(px, py), 0.05) for px, py in corners]
    beams = _marker(stamp, 'beams', 0, Marker.LINE_LIST, BEAM_FREE)
    beams.scale.x = 0.005
    for pose_i, reading in zip(robot.ir, ranges):
        hit = math.isfinite(reading)
        length = reading if hit else robot.ir_max_range
        ex, ey = (pose_i.x + length * math.cos(pose_i.heading),
                  pose_i.y + length * math.sin(pose_i.heading))
        beams.points += [_p(*world(pose_i.x, pose_i.y), 0.1), _p(*world(ex, ey), 0.1)]
        beams.colors += [BEAM_HIT if hit else BEAM_FREE] * 2
    return [foot, beams]


def scene(stamp, walls, world, robot, pose, ranges) -> MarkerArray:
    clear = Marker()
    clear.header.stamp = stamp
    clear.header.frame_id = FRAME_WORLD
    clear.action = Marker.DELETEALL
    return MarkerArray(markers=[clear] + arena_markers(stamp, walls, world)
                       + robot_markers(stamp, robot, pose, ranges))
