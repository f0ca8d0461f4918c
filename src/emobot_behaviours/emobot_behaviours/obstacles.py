"""A short-term memory of the obstacle points the rangers have seen, kept in odometry.

Each valid reading d of ranger i says that something lies at d from the sensor
somewhere across its beam (7 cm wide, paper §6.2). Where both neighbouring
beams see points within `surface_gap` of it, the reading lies inside a surface
(a wall seen by several beams) and the memory keeps the point on the beam's
axis, which in front of a wall seen at a slant is a phantom up to 3.5 cm x
sin(slant) short of it (on the safe side). Otherwise the reading is an end: a
wall's end, a corner, a post, whatever the beams see alone, and the object may
lie anywhere across the beam: the memory keeps the two points on the beam's
edges at d (an object hit by the middle lies between them, a few mm nearer at
most). The 18 beams leave gaps: the 2 cm end of a wall, a table leg or an outer
corner can sit between two beams while it is close. As the robot moves such an
object crosses a beam and is seen, and the memory keeps it after it has slipped
into a gap, in the odometry frame, so that the safety layer still knows it is
there. A reading of -inf ("closer than min_range", which the perception turns
into distance 0) gives points on the body's outline beside that sensor: the
worst case of "something within 0.10 m". Invalid (nan) and free (+inf) readings
add nothing, and readings beyond `memory_reach` are not kept (the noise grows
with the square of the distance; a far object is seen again when it matters).

The memory is a ring of `capacity` readings and a grid of squares in odometry,
CELL on a side for readings up to FAR, FAR_CELL beyond (where the noise is 1-3
cm): a reading whose beam axis point falls into a square that already holds one
replaces it, so a robot standing still, a beam resting on one spot of a wall or
the noise of far readings do not flood the ring, and the newest reading of each
spot is the one kept.

Odometry drifts, so the memory is short: a reading is forgotten after the robot
has moved `memory_distance` since it was taken (path length plus the turn times
the body's corner radius, so that turning on the spot counts too), and when the
ring is full (the oldest go first). Standing still forgets nothing: the odometry
does not drift then, and an object in a gap between the beams stays where it
was (a wall taken away is forgotten once the robot moves on).
"""
import math

import numpy as np

from emobot_common.angles import wrap_angle

EMPTY = complex(1e9, 0.0)
"""Where an empty slot of the ring sits: farther than any radius asked for."""


CELL, FAR, FAR_CELL = 0.015, 0.4, 0.05
"""The memory's grid: CELL squares (m) for readings nearer than FAR, FAR_CELL beyond."""
SURFACE_GAP = 0.05
SURFACE_SPREAD = 1.0
"""Two neighbouring beams see the same surface when their axis points are less than
SURFACE_GAP + SURFACE_SPREAD x the longer reading apart (adjacent beams diverge by 15-40°)."""
GRAZE = 0.34
"""A beam grazes a surface when the angle from its normal exceeds 70° (cos 70° = 0.34)."""
FLAT_TOLERANCE = 0.01
"""m a reading may fall short of its neighbours' line and still count as a flat surface."""
RAY_TOLERANCE = 0.005
"""m: a point this near a beam's axis or edge line is on it (a 1 cm object there would be hit)."""
NOISE_REFERENCE = 0.5
"""m: the robot model's noise_std holds at this distance and grows with its square (as in the
simulator)."""


def _axis_points(rangers, distances) -> dict:
    """The point on its beam's axis (base_link, x + iy) of every valid reading."""
    # nan < inf is False: an invalid reading has no point
    return {i: rangers[i][0] + d * rangers[i][1] for i, d in enumerate(distances) if d < math.inf}


def _neighbourhood(rangers, distances):
    """The axis points of the valid readings (_axis_points) and, for each, its surface neighbours:
    the neighbours (the one before, the one after; None where not) whose readings see the same
    surface, their axis points within SURFACE_GAP + SURFACE_SPREAD x the longer reading. Found once
    for a tick, and each pair of adjacent beams is looked at once (the test is symmetric in the
    two)."""
    axis_points = _axis_points(rangers, distances)
    n = len(distances)
    same = [False] * n  # same[i]: beams i and i + 1 (mod n) see the same surface
    for i, point in axis_points.items():
        j = (i + 1) % n
        other = axis_points.get(j)
        if other is not None:
            same[i] = (abs(other - point)
                       <= SURFACE_GAP + SURFACE_SPREAD * max(distances[i], distances[j]))
    neighbours = {i: ((i - 1) % n if same[i - 1] else None, (i + 1) % n if same[i] else None)
                  for i in axis_points}
    return axis_points, neighbours


def beam_points(rangers, distances, reach: float) -> dict:
    """Two points (base_link, x + iy) per reading up to `reach`: where the object it saw may be.

    rangers: (sensor position, beam axis, half beam across) per ranger, as complex numbers. A beam
    reads the nearest thing across its width, so the object lies at the reading d on one of the
    lines parallel to the axis within the beam. The neighbouring beams (any valid reading) tell on
    which: a neighbour whose axis point lies within SURFACE_GAP + SURFACE_SPREAD x the readings of
    this one sees the same surface, and the line through the points approximates it.
    - Both neighbours, and the reading is not nearer than the line through their points allows for
      a flat surface (a surface, flat or hollow here): the beam's edge that meets that line first
      is where a flat surface is hit: that one point, twice.
    - One neighbour (where the beams stop seeing a surface): the edge that meets the line through
      both points first, if it is on the neighbour's side; otherwise both edges.
    - No neighbour, a reading that sticks out in front of its neighbours' line (an end, a corner, a
      post alone in a beam), or a surface met at a graze: both edges.
    """
    return _beam_points(rangers, distances, reach, *_neighbourhood(rangers, distances))


def _beam_points(rangers, distances, reach, axis_points, neighbours) -> dict:
    out = {}
    for i, centre in axis_points.items():
        d = distances[i]
        if d > reach:
            continue
        sensor, axis, across = rangers[i]
        edges = (centre - across, centre + across)
        j, k = neighbours[i]
        before = None if j is None else axis_points[j]
        after = None if k is None else axis_points[k]
        if before is None and after is None:
            out[i] = edges
            continue
        if before is not None and after is not None:
            start, direction = before, after - before
        else:
            start, direction = centre, (before if after is None else after) - centre
        # q.imag: axis x direction, q.real: axis . direction
        q = axis.conjugate() * direction
        if abs(q.imag) < GRAZE * abs(direction):                  # the beam grazes the surface
            out[i] = edges
            continue
        # the edge that meets the line first
        upper = (across.conjugate() * direction).imag / q.imag > 0.0
        near_edge = edges[1] if upper else edges[0]
        if start is not centre:                                   # both neighbours
            # along the axis to their line
            expected = ((start - sensor).conjugate() * direction).imag / q.imag
            flat = d >= expected - abs(across) * abs(q.real / q.imag) - FLAT_TOLERANCE
            out[i] = (near_edge, near_edge) if flat else edges
        elif upper == (q.imag > 0.0):                             # on the neighbour's side
            out[i] = (near_edge, near_edge)
        else:
            out[i] = edges
    return out


def surface_ends(rangers, distances, reach: float, half_width: float) -> list:
    """Points (base_link, x + iy) where a surface seen behind may go on unseen, into the strip the
    body sweeps when it backs straight.

    The three rear rangers are parallel, so they leave blind strips within the body's width that
    backing straight never brings into a beam: the 5 cm beside each rear corner and 2 cm beside the
    middle beam. A wall or a pillar's face slanting into such a strip comes nearer to a corner than
    any reading. Where a beam facing within 45° of behind sees the end of a surface (one neighbour
    on it, _neighbourhood), the surface is taken to go on along the line through the two axis
    points, away from the neighbour, up to the body's side line (|y| = half_width) or the near
    edge of the next beam (which does not see it), whichever comes first: that point is kept.
    Readings up to min(reach, FAR) only, where the line's direction is good to a few degrees. The
    front rangers diverge, so an object ahead inside the body's width comes into a beam before the
    body reaches it; they need no such guess (and guessing there held wall following back at the
    ends of faces it was about to turn along)."""
    return _surface_ends(rangers, distances, reach, half_width,
                         *_neighbourhood(rangers, distances))


def _surface_ends(rangers, distances, reach, half_width, axis_points, neighbours) -> list:
    n, out = len(distances), []
    for i, centre in axis_points.items():
        axis = rangers[i][1]
        if (distances[i] > min(reach, FAR) or axis.real > -math.cos(math.pi / 4.0)
                or abs(centre.imag) >= half_width):
            continue
        before, after = neighbours[i]
        if (before is None) == (after is None):
            continue
        neighbour, following = (before, (i + 1) % n) if after is None else (after, (i - 1) % n)
        u = centre - axis_points[neighbour]
        if abs(u.imag) < 1e-6 * abs(u):
            continue  # along the strip: it crosses no side line
        u = u / abs(u)
        ends = [(math.copysign(half_width, u.imag) - centre.imag) / u.imag]
        sensor, next_axis, across = rangers[following]
        edge = min((sensor + across, sensor - across), key=lambda e: abs(e - rangers[i][0]))
        turn = (u.conjugate() * next_axis).imag                  # u x axis of the next beam
        if abs(turn) > 1e-9:
            at = ((edge - centre).conjugate() * next_axis).imag / turn
            if at > 0.0:
                ends.append(at)
        out.append(centre + min(ends) * u)
    return out


class ObstacleMemory:
    def __init__(self, robot, sectors, gains, capacity: int = 256):
        self.reach = min(gains['memory_reach'], robot.ir_max_range)
        self.max_travel = gains['memory_distance']
        self.corner = math.hypot(robot.length / 2.0, robot.width / 2.0)
        half = robot.ir_beam_width / 2.0
        # (sensor, axis, half beam across) per ranger
        self.rangers = [(complex(x, y), complex(math.cos(h), math.sin(h)),
                         half * complex(-math.sin(h), math.cos(h)))
                        for x, y, h in zip(sectors.x, sectors.y, sectors.heading)]
        self.capacity = int(capacity)
        self.sensors = np.array([r[0] for r in self.rangers])
        self.axes_conj = np.array([r[1].conjugate() for r in self.rangers])
        self.half_beam, self.min_range = half, robot.ir_min_range
        self.half_width = robot.width / 2.0
        self.max_range, self.noise_std = robot.ir_max_range, robot.ir_noise_std
        self.reset()

    def reset(self):
        self.points = np.full(2 * self.capacity, EMPTY)  # odometry frame, x + iy; two per reading
        self.travel_at = np.full(2 * self.capacity, -math.inf)  # odometer when each was taken
        self.keys = [None] * self.capacity               # the grid cell of each reading
        self.cells = {}                                  # grid cell -> reading
        self.head = 0                                    # the next reading to give out
        self.travel = 0.0                                # odometer: path + turn x corner radius
        self.pose = None                                 # odometry (x, y, yaw) of the last update
        self.guessed = np.zeros(0, dtype=complex)        # this tick's surface_ends, base_link
        self.stamp = None
        self._relative = None                            # _relative_now() until the points change

    def update(self, percept):
        """Take in one tick's readings (call once per tick, before the points are used)."""
        if self.stamp is not None and percept.stamp < self.stamp:
            self.reset()                                         # time went back: a new run
        if self.pose is not None:
            x, y, yaw = self.pose
            dyaw = wrap_angle(percept.yaw - yaw)
            self.travel += math.hypot(percept.x - x, percept.y - y) + self.corner * abs(dyaw)
        self.pose, self.stamp = (percept.x, percept.y, percept.yaw), percept.stamp
        self._relative = None
        origin, turn = (complex(percept.x, percept.y),
                        complex(math.cos(percept.yaw), math.sin(percept.yaw)))
        reach, cells, keys, points, travel_at = (self.reach, self.cells, self.keys, self.points,
                                                 self.travel_at)
        floor = math.floor
        distances = percept.distance_list
        # A guess is good for this tick's readings only: kept, it would outlive the readings it
        # came from (the robot turns, and the guess lies where a beam now sees nothing, though on
        # none of its lines)
        near = _neighbourhood(self.rangers, distances)
        self.guessed = np.array(
            _surface_ends(self.rangers, distances, reach, self.half_width, *near), dtype=complex)
        seen = _beam_points(self.rangers, distances, reach, *near)
        # far first: a near reading supersedes them
        for i in sorted(seen, key=lambda i: -distances[i]):
            first, second = seen[i]
            centre = origin + first * turn
            cx, cy = centre.real, centre.imag
            key = (FAR_CELL, floor(cx / FAR_CELL), floor(cy / FAR_CELL))
            if distances[i] < FAR:
                coarse = cells.get(key)
                key = (CELL, floor(cx / CELL), floor(cy / CELL))
                if coarse is not None:  # a far, noisier reading of this spot
                    points[2 * coarse] = points[2 * coarse + 1] = EMPTY
            reading = cells.get(key)
            if reading is None:
                reading = self.head
                self.head = (reading + 1) % self.capacity
                if keys[reading] is not None:
                    del cells[keys[reading]]  # the ring's oldest reading makes room
                keys[reading], cells[key] = key, reading
            points[2 * reading], points[2 * reading + 1] = centre, origin + second * turn
            travel_at[2 * reading] = travel_at[2 * reading + 1] = self.travel

    def around(self, radius: float) -> np.ndarray:
        """The remembered points within `radius` of the body's centre, and this tick's guesses of
        surfaces going on into the blind strips behind (surface_ends), in base_link, as x + iy."""
        if len(self.guessed) == 0:                               # most ticks: no guess to filter
            return self._around(radius)[0]
        guessed = self.guessed[np.abs(self.guessed) <= radius]
        return (np.concatenate([self._around(radius)[0], guessed])
                if len(guessed) else self._around(radius)[0])

    def _around(self, radius):
        if self.pose is None:
            return np.zeros(0, dtype=complex), np.zeros(0, dtype=int)
        relative, distance, recent, rotation = self._relative or self._relative_now()
        keep = np.flatnonzero((distance <= radius) & recent)
        return relative[keep] * rotation, keep

    def _relative_now(self):
        """(points - position, their distances, taken within max_travel, the rotation into
        base_link): what every _around of a tick shares, until update() or clear_seen_through()
        changes the points."""
        x, y, yaw = self.pose
        relative = self.points - complex(x, y)
        self._relative = (relative, np.abs(relative),
                          self.travel_at >= self.travel - self.max_travel,
                          complex(math.cos(yaw), -math.sin(yaw)))
        return self._relative

    def clear_seen_through(self, distances, radius: float) -> int:
        """Forget the remembered points within `radius` that a beam of this tick sees through: a
        point on one of a beam's lines (its axis or edges, within RAY_TOLERANCE) nearer than its
        reading, less the noise, and beyond min_range (nearer, a fold-back could hide an object). A
        wall taken away, a far reading's noise or the phantom edge of an end go; an object in a gap
        between the lines stays. Of an end's two edge points (the object lies anywhere between
        them) one goes only while the other stays, unseen through: when a beam sees through both,
        or through the last one left, the end may sit in the gap between two of its lines (a 2 cm
        wall end met head-on), and they stay until the memory forgets them with travel. A surface's
        point (both slots the same) goes as before. Returns how many went."""
        points, slots = self._around(radius)
        if len(points) == 0:
            return 0
        reading = np.where(np.isnan(distances), -math.inf, np.minimum(distances, self.max_range))
        free = reading - (3.0 * self.noise_std / NOISE_REFERENCE**2 * reading**2 + RAY_TOLERANCE)
        local = (points[None, :] - self.sensors[:, None]) * self.axes_conj[:, None]  # (beams, N)
        along, lateral = local.real, np.abs(local.imag)
        on_line = (lateral <= RAY_TOLERANCE) | (np.abs(lateral - self.half_beam) <= RAY_TOLERANCE)
        seen = (on_line & (along >= self.min_range) & (along < free[:, None])).any(axis=0)
        through = set(slots[seen].tolist())
        gone = np.array([slot for slot in through
                         if self.points[slot] == self.points[slot ^ 1]
                         or (slot ^ 1 not in through and self.points[slot ^ 1] != EMPTY)],
                        dtype=int)
        self.points[gone] = EMPTY
        self._relative = None
        return len(gone)
