"""Sensor models of the simulator: infrared rangers and the two light sensors.

All ray casts are vectorised with numpy against the wall outlines (WallEdges),
and one tick makes a single cast (Sensors.read): the 18 rangers' 3 rays each and
the lines of sight of the food lights in front of the right sensor, all rays
against all edges in one matrix product and a handful of element-wise passes.
The profile of the core showed the sensors, not the physics, to be the cost: at
this size (about 36 edges x 56 rays) every numpy pass costs about a microsecond,
so the cast uses as few passes as it can, and plain Python does the few lights.
"""
import math

import numpy as np

NOISE_REFERENCE_RANGE = 0.5  # m: the robot model's noise_std holds here, growing with the
                             # square of the distance
LIGHT_ACCEPTANCE_POWER = 4   # right sensor's response cos^k of incidence angle: half power at 33°
NOISE_CEILING = 2.0          # readings beyond this many max_range are +inf whatever the noise
                             # (8 sigma away)
LIGHT_NOISE = 0.01           # relative std of both light sensors


RAY_TERMS = 8
"""Rows of a ray's terms for WallEdges.solve: ox, oy, 1, dy, -dx, -(o x d), dx, dy."""


def ray_terms(ox, oy, dx, dy) -> list:
    """The terms of one ray o + t d (a column of the rays for WallEdges.solve)."""
    return [ox, oy, 1.0, dy, -dx, dx * oy - dy * ox, dx, dy]


class WallEdges:
    """The outlines of the walls as straight edges q + s e (s in [0, 1]), for the ray casts.

    Each wall piece of thickness t contributes its two long sides (the centre line
    offset by t/2 and lengthened by t/2 at both ends, like the rounded pymunk
    segment to within 3 mm at the corners); only a free end of an open wall (the
    tip of a wall standing into the room) adds a cap. Joints between pieces and
    closed polygons need no caps: a ray meets a long side first.

    A ray o + t d meets an edge at t = T / D, s = S / D with T = (q - o) x e,
    S = (q - o) x d and D = d x e, and it hits the edge where t >= 0 and
    0 <= s <= 1, that is where S (D - S) >= 0 (the sign of s (1 - s), without a
    division). T, S, D and D - S are bilinear in an edge term and a ray term, so
    with the edge terms stacked once into one block matrix (rows: T, S, D, D - S
    of every edge; columns: the RAY_TERMS) a cast of any number of rays is one
    matrix product, one division and four element-wise passes.
    """

    def __init__(self, walls):
        edges = []
        for wall in walls:
            r = wall.thickness / 2.0
            segments = wall.segments()
            for k, (x0, y0, x1, y1) in enumerate(segments):
                a, b = np.array([x0, y0]), np.array([x1, y1])
                u = (b - a) / np.linalg.norm(b - a)
                n = np.array([-u[1], u[0]]) * r
                a, b = a - u * r, b + u * r
                edges.append((a + n, b + n))
                edges.append((a - n, b - n))
                if not wall.closed and k == 0:
                    edges.append((a + n, a - n))
                if not wall.closed and k == len(segments) - 1:
                    edges.append((b + n, b - n))
        edges = np.array(edges, dtype=float).reshape(-1, 2, 2)
        self.edges = edges
        """(E, 2, 2): the start and end point of every edge."""
        q, e = edges[:, 0], edges[:, 1] - edges[:, 0]
        qx, qy, ex, ey = q[:, 0], q[:, 1], e[:, 0], e[:, 1]
        self.count = len(edges)
        terms = np.zeros((4, self.count, RAY_TERMS))
        terms[0, :, 0:3] = np.column_stack([-ey, ex, qx * ey - qy * ex])   # . [ox, oy, 1] = T
        terms[1, :, 3:6] = np.column_stack([qx, qy, np.ones_like(qx)])  # . [dy, -dx, -(o x d)] = S
        terms[2, :, 6:8] = np.column_stack([ey, -ex])                      # . [dx, dy] = D
        terms[3] = terms[2] - terms[1]                                     # D - S
        self._terms = terms.reshape(4 * self.count, RAY_TERMS)

    def solve(self, rays) -> np.ndarray:
        """First-hit distance of each ray (inf if none); the rays are the columns of
        their RAY_TERMS (see ray_terms)."""
        if self.count == 0:
            return np.full(rays.shape[1], np.inf)
        t_num, s_num, denom, rest = (self._terms @ rays).reshape(4, self.count, rays.shape[1])
        with np.errstate(divide='ignore', invalid='ignore'):
            t = t_num / denom
        # both conditions in one comparison; a NaN t (0 / 0: a ray along the edge's line) compares
        # false, and D = 0 (parallel) passes S (D - S) >= 0 only with S = 0, where t is +-inf or
        # NaN: no finite hit. In place in the product's rows, and the misses left out of the
        # minimum rather than set to inf: two passes fewer, the same minimum.
        np.multiply(s_num, rest, out=s_num)
        np.minimum(s_num, t, out=s_num)
        return np.minimum.reduce(t, axis=0, where=s_num >= 0.0, initial=np.inf)


class RayFan:
    """Rays fixed in base_link (the infrared beams), cast from any robot pose.

    The world-frame terms of a ray are linear in (cos yaw, sin yaw, x, y, 1,
    y cos - x sin, -x cos - y sin) for a pose (x, y, yaw), so the fan keeps the
    matrix of that map for all its rays (found by evaluating the transform at
    the unit vectors) and moving it to a pose is one small matrix-vector product.
    """

    def __init__(self, origins, directions):
        self.size = len(origins)
        basis = np.eye(7)
        columns = [self._transform(origins, directions, *unit) for unit in basis]
        self._map = np.stack(columns, axis=-1).reshape(RAY_TERMS * self.size, 7)

    @staticmethod
    def _transform(origins, directions, c, s, x, y, one, cross_x, cross_y):
        """The ray terms at the pose whose coefficients are (c, s, x, y, one, cross_x, cross_y);
        linear in them, so valid for unit vectors too."""
        ox, oy, dx, dy = origins[:, 0], origins[:, 1], directions[:, 0], directions[:, 1]
        wdx, wdy = c * dx - s * dy, s * dx + c * dy
        # -(o' x d') = -(o x d) + (y cos - x sin) dx + (-x cos - y sin) dy: rotation keeps o x d
        return np.array([c * ox - s * oy + x, s * ox + c * oy + y, np.full_like(ox, one),
                         wdy, -wdx, -(ox * dy - oy * dx) * one + cross_x * dx + cross_y * dy,
                         wdx, wdy])

    def rays(self, x, y, yaw) -> np.ndarray:
        """The fan's ray terms (RAY_TERMS x rays) at pose (x, y, yaw)."""
        c, s = math.cos(yaw), math.sin(yaw)
        pose = np.array([c, s, x, y, 1.0, y * c - x * s, -x * c - y * s])
        # np.dot: less overhead than @ here
        return np.dot(self._map, pose).reshape(RAY_TERMS, self.size)


def fold_back(distance, min_range):
    """What a Sharp-type triangulating ranger reports for a true distance.

    Its output voltage peaks at min_range and falls again for nearer objects
    (roughly in proportion to the distance), so a reading cannot tell 5 cm from
    20 cm: below min_range the reported distance is min_range^2 / d, which goes
    beyond max_range (+inf, nothing seen) for very near objects. The simulator
    reports this, not a clamp and not -inf: a real ranger cannot know it is too close.
    (max(d, min_range^2 / d) is exactly that: the second term is the larger one below min_range.)
    """
    distance = np.asarray(distance, dtype=float)
    with np.errstate(divide='ignore'):
        return np.maximum(distance, (min_range * min_range) / distance)


class IrModel:
    """The infrared rangers of the robot description: each beam is rays_per_beam parallel rays
    spread over beam_width; a beam reads the nearest of its rays (REP 117 values)."""

    def __init__(self, robot):
        self.min_range, self.max_range = robot.ir_min_range, robot.ir_max_range
        self.noise_std = robot.ir_noise_std
        n = robot.ir_rays_per_beam
        spread = (np.linspace(-robot.ir_beam_width / 2, robot.ir_beam_width / 2, n) if n > 1
                  else np.zeros(1))
        origins, directions = [], []
        # ray-major: row j of (rays_per_beam, count) is offset j of every beam
        for lateral in spread:
            for pose in robot.ir:
                c, s = math.cos(pose.heading), math.sin(pose.heading)
                origins.append((pose.x - s * lateral, pose.y + c * lateral))
                directions.append((c, s))
        self.rays_per_beam = len(spread)
        self.count = len(robot.ir)
        self.fan = RayFan(np.array(origins), np.array(directions))

    def rays(self, x, y, yaw) -> np.ndarray:
        """The terms of all rays (rays_per_beam x count of them, ray-major) at pose (x, y, yaw)."""
        return self.fan.rays(x, y, yaw)

    def true_distances(self, hits) -> np.ndarray:
        """Noise-free distance of each beam to the nearest wall (m, inf if none),
        from the rays' hits."""
        return hits.reshape(self.rays_per_beam, self.count).min(axis=0)

    def readings(self, hits, noise=None) -> np.ndarray:
        """Readings in m from the rays' hits: fold-back below min_range, Gaussian noise
        growing with the square of the reading, +inf beyond max_range; noise is
        standard normal draws (None: exact readings)."""
        reading = fold_back(self.true_distances(hits), self.min_range)
        if noise is not None:
            # keeps inf out of the arithmetic
            reading = np.minimum(reading, NOISE_CEILING * self.max_range)
            reading += (self.noise_std / NOISE_REFERENCE_RANGE ** 2) * np.square(reading) * noise
            # the peak of the curve: nothing reads nearer
            np.maximum(reading, self.min_range, out=reading)
        reading[reading > self.max_range] = np.inf
        return reading


class LightModel:
    """The right light sensor (food lights in the walls) and the ceiling sensor (home spot).

    Right: lux = ambient + sum over lights in line of sight of
    I cos(emission angle) cos^k(incidence angle) / d^2, lights behind the sensor
    or behind their wall giving nothing. Ceiling: ambient + the home's lux inside
    its ellipse, fading outside the rim as exp(-(distance outside / falloff)^2).
    """
    noise = LIGHT_NOISE
    in_view_lux = 50.0
    """Default threshold of Simulator.food_in_view: a light adding this much is 'seen'."""

    def __init__(self, robot, world):
        self.world = world
        self.right = robot.light_right
        self.ceiling = robot.light_ceiling
        lights = world.lights
        self.ids = tuple(light.id for light in lights)
        self.facing = [(math.cos(light.facing), math.sin(light.facing)) for light in lights]
        self.intensity = [light.intensity for light in lights]
        # The lamp's glass sits just off its wall's surface: the line of sight misses its own wall.
        offset = max(w.thickness for w in world.walls) / 2.0 + 0.002
        self.position = [(light.x + fx * offset, light.y + fy * offset)
                         for light, (fx, fy) in zip(lights, self.facing)]

    def sight_lines(self, x, y, yaw):
        """Lux each food light would add at the right sensor if nothing stood between
        (plain Python for the few lights: numpy's per-call cost would dominate), and
        the lines of sight to check: [(light index, distance)] and their ray terms
        as columns (None when no light is in front of the sensor)."""
        c, s = math.cos(yaw), math.sin(yaw)
        sx, sy = x + c * self.right.x - s * self.right.y, y + s * self.right.x + c * self.right.y
        ax, ay = math.cos(yaw + self.right.heading), math.sin(yaw + self.right.heading)
        lux, lit, rays = [], [], []
        for i, ((lx, ly), (fx, fy), intensity) in enumerate(
                zip(self.position, self.facing, self.intensity)):
            wx, wy = lx - sx, ly - sy
            dist = max(math.hypot(wx, wy), 0.02)
            cos_in, cos_out = (wx * ax + wy * ay) / dist, -(wx * fx + wy * fy) / dist
            if cos_in > 0.0 and cos_out > 0.0:
                lux.append(intensity * cos_out * cos_in ** LIGHT_ACCEPTANCE_POWER / (dist * dist))
                lit.append((i, dist))
                rays.append(ray_terms(sx, sy, wx / dist, wy / dist))
            else:
                lux.append(0.0)
        return lux, lit, (np.array(rays).T if rays else None)

    @staticmethod
    def shaded(lux, lit, hits) -> list:
        """The lux of sight_lines with the lights whose line of sight hits a wall first
        set to 0."""
        lux = list(lux)
        for (i, dist), hit in zip(lit, hits):
            if hit < dist:
                lux[i] = 0.0
        return lux

    def ceiling_position(self, x, y, yaw):
        c, s = math.cos(yaw), math.sin(yaw)
        return (x + c * self.ceiling.x - s * self.ceiling.y,
                y + s * self.ceiling.x + c * self.ceiling.y)

    def ceiling_lux(self, x, y, yaw) -> float:
        """The ceiling sensor's lux, noise-free."""
        home = self.world.home
        outside = home.normalised_radius(*self.ceiling_position(x, y, yaw)) - 1.0
        fade = (1.0 if outside <= 0.0 else
                math.exp(-(outside * math.sqrt(home.rx * home.ry) / home.falloff) ** 2))
        return self.world.ambient_lux + home.lux * fade

    def in_view(self, edges, x, y, yaw, min_lux=None) -> tuple:
        """Ids of the lights adding at least min_lux (default in_view_lux) at the right sensor."""
        threshold = self.in_view_lux if min_lux is None else min_lux
        lux, lit, rays = self.sight_lines(x, y, yaw)
        if rays is not None:
            lux = self.shaded(lux, lit, edges.solve(rays))
        return tuple(i for i, value in zip(self.ids, lux) if value >= threshold)


class Sensors:
    """The rangers and the light sensors of one robot in one world, read with one cast per tick."""

    def __init__(self, robot, world):
        self.ir = IrModel(robot)
        self.light = LightModel(robot, world)

    def read(self, edges, x, y, yaw, ir_noise=None) -> tuple:
        """(ranges, right lux, ceiling lux) at pose (x, y, yaw): the IR rays and the
        lines of sight to the lights cast together; lux noise-free,
        ir_noise as IrModel.readings."""
        rays = self.ir.rays(x, y, yaw)
        lux, lit, sight = self.light.sight_lines(x, y, yaw)
        if sight is not None:
            rays = np.concatenate((rays, sight), axis=1)
        hits = edges.solve(rays)
        n = self.ir.fan.size
        right = self.light.world.ambient_lux + sum(self.light.shaded(lux, lit, hits[n:]))
        return self.ir.readings(hits[:n], ir_noise), right, self.light.ceiling_lux(x, y, yaw)
