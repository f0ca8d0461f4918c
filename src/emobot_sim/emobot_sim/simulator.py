"""The headless simulator: the six-wheel robot in its arena, stepped in-process.

No rclpy here: the node (node.py), the experiments and the benchmark all drive
this one class. Physics is pymunk (rigid body, friction-limited skid steer,
walls as static segments); the sensors are computed with numpy from the current
pose, with seeded noise, so that the same seed gives the same run.

The drive follows the pymunk tank example: a kinematic "control" body moves
exactly as the two tracks command, and a pivot joint and a gear joint whose
forces are capped by floor friction drag the robot body after it. So the robot
accelerates, turns and slips sideways only as far as traction allows, and a wall
stops it through the contact solver instead of being passed through.
"""
import math

import numpy as np
import pymunk

from emobot_common.angles import wrap_angle
from emobot_common.drive import track_speeds
from emobot_common.robot_model import load_robot
from emobot_common.sensor_frame import SensorFrame

from emobot_sim.sensors import Sensors, WallEdges

GRAVITY = 9.81
ROBOT_TYPE, WALL_TYPE = 1, 2
COLLISION_SLOP = 0.0005      # m of overlap pymunk tolerates before pushing apart (its default,
                             # 0.1, is 10 cm)
ODOM_SCALE_NOISE = 0.02      # relative std of each track's travelled distance per control tick
ODOM_GAIN_ERROR = 0.005      # relative std of each track's calibration error, fixed for a run
                             # (the drift)


def _finite_positive(name, value):
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name} must be a finite number > 0, got {value}')
    return value


class Simulator:
    """One robot in one world; time advances only through step() and step_physics()."""

    def __init__(self, world, robot=None, seed: int = 0, physics_rate: float = 100.0,
                 sensor_rate: float = 20.0, *, noise: bool = True):
        """Build the arena and put the robot at world.start.

        physics_rate / sensor_rate must be a whole number: a control period is that
        many physics steps. noise=False gives exact sensors and odometry (tests).
        """
        self.world = world
        self.robot = load_robot(robot) if robot is None or isinstance(robot, str) else robot
        self._num_ir = len(self.robot.ir)
        self.physics_rate = _finite_positive('physics_rate', physics_rate)
        self.sensor_rate = _finite_positive('sensor_rate', sensor_rate)
        ratio = self.physics_rate / self.sensor_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f'physics_rate ({physics_rate}) must be a whole multiple of '
                             f'sensor_rate ({sensor_rate})')
        self.substeps = int(round(ratio))
        self.dt = 1.0 / self.physics_rate
        # the most a track's speed changes in a step
        self._accel_step = self.robot.max_track_accel * self.dt
        self.period = 1.0 / self.sensor_rate
        self.noise = bool(noise)
        self._rng = np.random.Generator(np.random.PCG64(seed))
        self._steps = 0
        self._offsets = {}           # wall id -> (dx, dy, dyaw) of the moved movable walls
        self._removed = set()

        self.space = pymunk.Space()
        self.space.collision_slop = COLLISION_SLOP
        self.space.iterations = 20
        self._build_robot()
        self._wall_shapes = {}
        for wall in world.walls:
            self._add_wall_shapes(wall)
        self.contacts = 0
        """Cumulative number of contact events: times the body went from touching no wall
        to touching one."""
        self._touching = 0
        self._check_start_clear()
        self.space.on_collision(ROBOT_TYPE, WALL_TYPE, begin=self._on_begin,
                                separate=self._on_separate)

        self._sensors = Sensors(self.robot, world)
        self._light = self._sensors.light
        self._edges = WallEdges(self._current_walls())
        # Tracks: speeds now (after the acceleration limit) and distance since the last tick.
        self._track = [0.0, 0.0]
        self._travelled = [0.0, 0.0]
        self._targets_for = (None, None)
        self._targets = (0.0, 0.0)
        gains = self._rng.normal(0.0, ODOM_GAIN_ERROR, 2) if self.noise else np.zeros(2)
        self._odom_gain = (1.0 + float(gains[0]), 1.0 + float(gains[1]))
        self._odom = [0.0, 0.0, 0.0, 0.0, 0.0]  # x, y, yaw, v, omega in the odom frame
        self._frame = self._sense()

    # --- construction --------------------------------------------------------
    def _build_robot(self):
        r = self.robot
        self.body = pymunk.Body(r.mass, pymunk.moment_for_box(r.mass, (r.length, r.width)))
        x, y, yaw = self.world.start
        self.body.position = (x, y)
        self.body.angle = yaw
        shape = pymunk.Poly.create_box(self.body, (r.length, r.width))
        shape.friction = 1.0            # pymunk multiplies: the wall's friction decides
        shape.elasticity = 0.0
        shape.collision_type = ROBOT_TYPE
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = (x, y)
        traction = self.world.floor_friction * r.mass * GRAVITY
        pivot = pymunk.PivotJoint(self.control, self.body, (0.0, 0.0), (0.0, 0.0))
        pivot.max_bias = 0.0            # no position correction: velocity matching only
        pivot.max_force = traction      # Coulomb friction of the tracks: beyond it the body slips
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = traction * r.track_width / 2.0   # the tracks' friction on their lever arm
        self.space.add(self.body, shape, self.control, pivot, gear)

    def _check_start_clear(self):
        """A start pose with the footprint inside a wall would leave the robot stuck (or shot out
        by the contact solver): refuse it, naming the world file and the wall."""
        shape = next(iter(self.body.shapes))
        for hit in self.space.shape_query(shape):
            if hit.shape.collision_type != WALL_TYPE:
                continue
            # penetration
            depth = max((abs(p.distance) for p in hit.contact_point_set.points), default=0.0)
            if depth > COLLISION_SLOP:
                wall = next(w for w, shapes in self._wall_shapes.items() if hit.shape in shapes)
                x, y, yaw = self.world.start
                raise ValueError(
                    f'{self.world.source}: start: the robot '
                    f'({self.robot.length} x {self.robot.width} m) '
                    f'at ({x:g}, {y:g}, {math.degrees(yaw):g} deg) overlaps wall {wall!r} by '
                    f'{depth * 100:.1f} cm: move the start pose clear of the walls')

    def _current_walls(self):
        out = []
        for wall in self.world.walls:
            if wall.id in self._removed:
                continue
            offset = self._offsets.get(wall.id)
            out.append(wall.moved(*offset) if offset else wall)
        return out

    def _add_wall_shapes(self, wall):
        shapes = []
        for x0, y0, x1, y1 in wall.segments():
            seg = pymunk.Segment(self.space.static_body, (x0, y0), (x1, y1), wall.thickness / 2.0)
            seg.friction = self.world.wall_friction
            seg.elasticity = 0.0
            seg.collision_type = WALL_TYPE
            shapes.append(seg)
        self.space.add(*shapes)
        self._wall_shapes[wall.id] = shapes

    def _on_begin(self, arbiter, space, data):
        if self._touching == 0:
            self.contacts += 1
        self._touching += 1

    def _on_separate(self, arbiter, space, data):
        self._touching = max(0, self._touching - 1)

    # --- the state -----------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated seconds since the start (an exact multiple of the physics step)."""
        return self._steps / self.physics_rate

    @property
    def pose(self) -> tuple:
        """Ground truth (x, y, yaw) of base_link in the world frame; yaw in (-pi, pi]."""
        x, y = self.body.position
        return float(x), float(y), wrap_angle(self.body.angle)

    @property
    def twist(self) -> tuple:
        """Ground truth (v forward, v sideways, omega) in base_link."""
        vx, vy = self.body.velocity
        c, s = math.cos(self.body.angle), math.sin(self.body.angle)
        return c * vx + s * vy, -s * vx + c * vy, float(self.body.angular_velocity)

    @property
    def in_contact(self) -> bool:
        """True while the body touches a wall."""
        return self._touching > 0

    @property
    def track_speeds(self) -> tuple:
        """(left, right) track speeds in m/s, after the acceleration limit."""
        return tuple(self._track)

    def walls(self) -> list:
        """The walls as they stand now (moved walls moved, removed walls left out)."""
        return self._current_walls()

    # --- commands and physics ------------------------------------------------
    def track_targets(self, v: float, omega: float) -> tuple:
        """(left, right) track speeds for a command (emobot_common.drive.track_speeds)."""
        r = self.robot
        return track_speeds(v, omega, r.track_width, r.max_track_speed, r.max_speed,
                            r.max_turn_rate)

    def step_physics(self, v: float, omega: float):
        """One physics step of 1/physics_rate with command (v m/s, omega rad/s); no sensing."""
        if self._targets_for != (v, omega):
            self._targets = self.track_targets(v, omega)
            self._targets_for = (v, omega)
        limit, dt = self._accel_step, self.dt
        left, right = self._track
        change_left, change_right = self._targets[0] - left, self._targets[1] - right
        if change_left:
            left += (limit if change_left > limit else
                     (-limit if change_left < -limit else change_left))
        if change_right:
            right += (limit if change_right > limit else
                      (-limit if change_right < -limit else change_right))
        self._track[0], self._track[1] = left, right
        travelled = self._travelled
        travelled[0] += left * dt
        travelled[1] += right * dt
        speed = (left + right) / 2.0
        angle = self.body.angle
        # follows the heading
        self.control.velocity = (speed * math.cos(angle), speed * math.sin(angle))
        # the kinematic body keeps its angular velocity until set again
        if change_left or change_right:
            self.control.angular_velocity = (right - left) / self.robot.track_width
        self.space.step(dt)
        self._steps += 1

    def step(self, v: float, omega: float) -> SensorFrame:
        """Hold (v, omega) for one control period (1/sensor_rate), return the new SensorFrame."""
        for _ in range(self.substeps):
            self.step_physics(v, omega)
        self._frame = self._sense()
        return self._frame

    def observe(self) -> SensorFrame:
        """The SensorFrame of the current time (a copy; the same readings until the next step)."""
        f = self._frame
        return SensorFrame(stamp=f.stamp, ranges=f.ranges.copy(), light_right=f.light_right,
                           light_ceiling=f.light_ceiling, x=f.x, y=f.y, yaw=f.yaw, v=f.v,
                           omega=f.omega)

    # --- sensors -------------------------------------------------------------
    def _sense(self) -> SensorFrame:
        x, y, yaw = self.pose
        n = self._num_ir
        noise = self._rng.standard_normal(n + 4) if self.noise else None
        ranges, right, ceiling = self._sensors.read(self._edges, x, y, yaw,
                                                    None if noise is None else noise[:n])
        # Python floats: cheaper than numpy scalars
        scalars = None if noise is None else noise[n:].tolist()
        odom = self._odometry(None if scalars is None else scalars[:2])
        if scalars is not None:
            right *= 1.0 + self._light.noise * scalars[2]
            ceiling *= 1.0 + self._light.noise * scalars[3]
        return SensorFrame(stamp=self.time, ranges=ranges, light_right=max(0.0, float(right)),
                           light_ceiling=max(0.0, float(ceiling)), x=odom[0], y=odom[1],
                           yaw=odom[2], v=odom[3], omega=odom[4])

    def _odometry(self, noise):
        """Dead reckoning from the track distances of the last tick (wheels, not ground truth:
        a track spinning against a wall still counts), with per-tick noise and a fixed
        calibration error per track, so that the odometry drifts as real odometry does."""
        left = self._travelled[0] * self._odom_gain[0]
        right = self._travelled[1] * self._odom_gain[1]
        if noise is not None:
            left *= 1.0 + ODOM_SCALE_NOISE * float(noise[0])
            right *= 1.0 + ODOM_SCALE_NOISE * float(noise[1])
        self._travelled = [0.0, 0.0]
        ds = (left + right) / 2.0
        dyaw = (right - left) / self.robot.track_width
        odom = self._odom
        mid = odom[2] + dyaw / 2.0
        odom[0] += ds * math.cos(mid)
        odom[1] += ds * math.sin(mid)
        odom[2] = wrap_angle(odom[2] + dyaw)
        ticks = self.period if self._steps else 1.0
        odom[3], odom[4] = ds / ticks, dyaw / ticks
        return tuple(odom)

    # --- ground truth for evaluation -----------------------------------------
    def food_in_view(self, min_lux: float = None) -> tuple:
        """Ids of the food lights the right sensor sees now with at least min_lux each
        (noise-free; default LightModel.in_view_lux)."""
        x, y, yaw = self.pose
        return self._light.in_view(self._edges, x, y, yaw, min_lux)

    def at_home(self) -> bool:
        """True while the ceiling sensor is over the home ellipse."""
        x, y, yaw = self.pose
        cx, cy = self._light.ceiling_position(x, y, yaw)
        return self.world.home.normalised_radius(cx, cy) <= 1.0

    # --- changing the world during a run -------------------------------------
    def move_wall(self, wall_id: str, dx: float = 0.0, dy: float = 0.0, dyaw: float = 0.0):
        """Place a movable wall at its original place rotated by dyaw (rad) about its
        first point and shifted by (dx, dy) m; this also puts back a removed wall.
        The offset is absolute (from the world file), not added to the last move."""
        wall = self._movable(wall_id)
        for name, value in (('dx', dx), ('dy', dy), ('dyaw', dyaw)):
            if not math.isfinite(value):
                raise ValueError(f'move_wall {wall_id!r}: {name} must be finite, got {value}')
        self._drop_wall_shapes(wall_id)
        self._removed.discard(wall_id)
        self._offsets[wall_id] = (float(dx), float(dy), float(dyaw))
        self._add_wall_shapes(wall.moved(dx, dy, dyaw))
        self._edges = WallEdges(self._current_walls())

    def remove_wall(self, wall_id: str):
        """Take a movable wall out of the arena (move_wall puts it back)."""
        self._movable(wall_id)
        self._drop_wall_shapes(wall_id)
        self._removed.add(wall_id)
        self._edges = WallEdges(self._current_walls())

    def _movable(self, wall_id):
        wall = self.world.walls_by_id.get(wall_id)
        if wall is None:
            raise ValueError(f'no wall {wall_id!r} in world {self.world.name!r} '
                             f'(walls: {list(self.world.walls_by_id)})')
        if not wall.movable:
            raise ValueError(
                f'wall {wall_id!r} of world {self.world.name!r} is not marked movable')
        return wall

    def _drop_wall_shapes(self, wall_id):
        shapes = self._wall_shapes.pop(wall_id, ())
        if shapes:
            self.space.remove(*shapes)
