"""Sensor models of the simulator: infrared rangers and the two light sensors.

All ray casts are vectorised with numpy against the wall outlines (WallEdges):
one tick of the 18 rangers with 3 rays each is a single (rays x edges) solve.
The profile of the core showed the sensors, not the physics, to be the cost,
and within them numpy's per-call overhead, not arithmetic: hence matrix forms
that need few calls, and plain Python for the handful of lights.
"""
import math

import numpy as np

from emobot_common.contract import NUM_IR

NOISE_REFERENCE_RANGE = 0.5  # m: the robot model's noise_std holds here, growing with the square of the distance
LIGHT_ACCEPTANCE_POWER = 4   # right sensor's response cos^k of the incidence angle: half power at 33°
NOISE_CEILING = 2.0          # readings beyond this many max_range are +inf whatever the noise (8 sigma away)
LIGHT_NOISE = 0.01           # relative std of both light sensors


class WallEdges:
    """The outlines of the walls as straight edges q + s e (s in [0, 1]), for the ray casts.

    Each wall piece of thickness t contributes its two long sides (the centre line
    offset by t/2 and lengthened by t/2 at both ends, like the rounded pymunk
    segment to within 3 mm at the corners); only a free end of an open wall (the
    tip of a wall standing into the room) adds a cap. Joints between pieces and
    closed polygons need no caps: a ray meets a long side first.

    A ray o + t d meets an edge at t = ((q - o) x e) / (d x e), s = ((q - o) x d) / (d x e).
    Both numerators and the denominator are bilinear in a ray term and an edge
    term, so with the edge terms stacked here once (`_t`, `_s`, `_d`) each cast
    is three small matrix products instead of a dozen element-wise passes.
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
        q, e = edges[:, 0], edges[:, 1] - edges[:, 0]
        qx, qy, ex, ey = q[:, 0], q[:, 1], e[:, 0], e[:, 1]
        # Edge terms as (E, k) rows, ray terms as (k, R) columns: the products are (edges x rays),
        # and numpy reduces over the first axis several times faster than over the last.
        self._t = np.column_stack([-ey, ex, qx * ey - qy * ex])   # . [ox, oy, 1] = (q - o) x e
        self._s = np.column_stack([qx, qy, np.ones_like(qx)])     # . [dy, -dx, -(o x d)] = (q - o) x d
        self._d = np.column_stack([ey, -ex])                      # . [dx, dy] = d x e

    def solve(self, ray_t, ray_s, ray_d) -> np.ndarray:
        """First-hit distance per ray (inf if none) from the ray terms as columns:
        [ox, oy, 1], [dy, -dx, -(o x d)] and [dx, dy]."""
        denom = self._d @ ray_d
        with np.errstate(divide='ignore', invalid='ignore'):
            t = (self._t @ ray_t) / denom
            s = (self._s @ ray_s) / denom
        np.putmask(t, (s < 0.0) | (s > 1.0) | ~(t >= 0.0), np.inf)
        return np.minimum.reduce(t, axis=0, initial=np.inf)


class RayFan:
    """Rays fixed in base_link (the infrared beams), cast from any robot pose.

    The ray terms in the world frame are linear in the base_link ones, so moving
    the fan to a pose is three 3x3 (or 2x2) matrix products, not a transform of
    every origin and direction."""

    def __init__(self, origins, directions):
        ox, oy, dx, dy = origins[:, 0], origins[:, 1], directions[:, 0], directions[:, 1]
        self._t = np.array([ox, oy, np.ones_like(ox)])
        self._s = np.array([dx, dy, ox * dy - oy * dx])
        self._d = np.array([dx, dy])

    def cast(self, edges: WallEdges, x, y, yaw) -> np.ndarray:
        c, s = math.cos(yaw), math.sin(yaw)
        ray_t = np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]]) @ self._t
        # [dy', -dx', -(o' x d')] with d' = R d and o' x d' = o x d + (x, y) x d'
        ray_s = np.array([[s, c, 0.0], [-c, s, 0.0], [y * c - x * s, -x * c - y * s, -1.0]]) @ self._s
        ray_d = np.array([[c, -s], [s, c]]) @ self._d
        return edges.solve(ray_t, ray_s, ray_d)


def fold_back(distance, min_range):
    """What a Sharp-type triangulating ranger reports for a true distance.

    Its output voltage peaks at min_range and falls again for nearer objects
    (roughly in proportion to the distance), so a reading cannot tell 5 cm from
    20 cm: below min_range the reported distance is min_range^2 / d, which goes
    beyond max_range (+inf, nothing seen) for very near objects. The simulator
    reports this, not a clamp and not -inf: a real ranger cannot know it is too close.
    """
    distance = np.asarray(distance, dtype=float)
    with np.errstate(divide='ignore'):
        return np.where(distance < min_range, min_range * min_range / distance, distance)


class IrModel:
    """The 18 infrared rangers: each beam is rays_per_beam parallel rays spread over
    beam_width; a beam reads the nearest of its rays (REP 117 values)."""

    def __init__(self, robot):
        self.min_range, self.max_range = robot.ir_min_range, robot.ir_max_range
        self.noise_std = robot.ir_noise_std
        n = robot.ir_rays_per_beam
        spread = np.linspace(-robot.ir_beam_width / 2, robot.ir_beam_width / 2, n) if n > 1 else np.zeros(1)
        origins, directions = [], []
        for lateral in spread:              # ray-major: row j of (rays_per_beam, NUM_IR) is offset j of every beam
            for pose in robot.ir:
                c, s = math.cos(pose.heading), math.sin(pose.heading)
                origins.append((pose.x - s * lateral, pose.y + c * lateral))
                directions.append((c, s))
        self.rays_per_beam = len(spread)
        self.fan = RayFan(np.array(origins), np.array(directions))

    def true_distances(self, edges, x, y, yaw) -> np.ndarray:
        """Noise-free distance of each beam to the nearest wall (m, inf if none)."""
        return np.minimum.reduce(self.fan.cast(edges, x, y, yaw).reshape(self.rays_per_beam, NUM_IR), axis=0)

    def read(self, edges, x, y, yaw, noise=None) -> np.ndarray:
        """Readings in m: fold-back below min_range, Gaussian noise growing with the
        square of the reading, +inf beyond max_range; noise is standard normal draws."""
        reading = fold_back(self.true_distances(edges, x, y, yaw), self.min_range)
        if noise is not None:
            reading = np.minimum(reading, NOISE_CEILING * self.max_range)   # keeps inf out of the arithmetic
            reading += (self.noise_std / NOISE_REFERENCE_RANGE ** 2) * np.square(reading) * noise
            reading = np.maximum(reading, self.min_range)   # the peak of the curve: nothing reads nearer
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
        self.ids = tuple(l.id for l in lights)
        self.facing = [(math.cos(l.facing), math.sin(l.facing)) for l in lights]
        self.intensity = [l.intensity for l in lights]
        # The lamp's glass sits just off its wall's surface, so the line of sight does not hit its own wall.
        offset = max(w.thickness for w in world.walls) / 2.0 + 0.002
        self.position = [(l.x + fx * offset, l.y + fy * offset) for l, (fx, fy) in zip(lights, self.facing)]

    def _contributions(self, edges, x, y, yaw) -> list:
        """Lux each food light adds at the right sensor. Plain Python for the few
        lights (numpy's per-call cost would dominate), then one cast for the line
        of sight of those in front of the sensor."""
        c, s = math.cos(yaw), math.sin(yaw)
        sx, sy = x + c * self.right.x - s * self.right.y, y + s * self.right.x + c * self.right.y
        ax, ay = math.cos(yaw + self.right.heading), math.sin(yaw + self.right.heading)
        lux, lit, rays = [], [], ([], [], [])
        for i, ((lx, ly), (fx, fy), intensity) in enumerate(zip(self.position, self.facing, self.intensity)):
            wx, wy = lx - sx, ly - sy
            dist = max(math.hypot(wx, wy), 0.02)
            cos_in, cos_out = (wx * ax + wy * ay) / dist, -(wx * fx + wy * fy) / dist
            if cos_in > 0.0 and cos_out > 0.0:
                lux.append(intensity * cos_out * cos_in ** LIGHT_ACCEPTANCE_POWER / (dist * dist))
                lit.append((i, dist))
                dx, dy = wx / dist, wy / dist
                rays[0].append((sx, sy, 1.0))
                rays[1].append((dy, -dx, dx * sy - dy * sx))
                rays[2].append((dx, dy))       # one column per ray, transposed below
            else:
                lux.append(0.0)
        if lit:
            hits = edges.solve(*(np.array(r).T for r in rays))
            for (i, dist), hit in zip(lit, hits):
                if hit < dist:
                    lux[i] = 0.0
        return lux

    def ceiling_position(self, x, y, yaw):
        c, s = math.cos(yaw), math.sin(yaw)
        return x + c * self.ceiling.x - s * self.ceiling.y, y + s * self.ceiling.x + c * self.ceiling.y

    def read(self, edges, x, y, yaw) -> tuple:
        """(right lux, ceiling lux), noise-free."""
        right = self.world.ambient_lux + sum(self._contributions(edges, x, y, yaw))
        home = self.world.home
        outside = home.normalised_radius(*self.ceiling_position(x, y, yaw)) - 1.0
        fade = 1.0 if outside <= 0.0 else math.exp(-(outside * math.sqrt(home.rx * home.ry) / home.falloff) ** 2)
        return right, self.world.ambient_lux + home.lux * fade

    def in_view(self, edges, x, y, yaw, min_lux=None) -> tuple:
        threshold = self.in_view_lux if min_lux is None else min_lux
        lux = self._contributions(edges, x, y, yaw)
        return tuple(i for i, value in zip(self.ids, lux) if value >= threshold)
