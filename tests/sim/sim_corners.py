"""Corner turns of an arena, computed from its wall geometry alone (a test helper).

The walls become a planar graph (a wall end lying on another wall splits it,
which is how a wall standing into the room joins the outer wall). Walking every
face of that graph with the face on the left, the turn at each vertex is the
angle the walk turns there; the free space is the face that contains the start
pose, plus the holes (free-standing obstacles) inside it.
"""
import math

import numpy as np

EPS = 1e-6


def _key(p):
    return (round(float(p[0]), 6), round(float(p[1]), 6))


def _graph(walls):
    pieces = [tuple(map(tuple, s.reshape(2, 2))) for w in walls for s in w.segments()]
    ends = {_key(p) for piece in pieces for p in piece}
    neighbours = {}
    for a, b in pieces:
        a, b = np.array(a), np.array(b)
        d = b - a
        cuts = [0.0, 1.0]
        for p in ends:
            t = float(np.dot(np.array(p) - a, d) / np.dot(d, d))
            if EPS < t < 1 - EPS and np.linalg.norm(a + t * d - p) < EPS:
                cuts.append(t)
        cuts.sort()
        for t0, t1 in zip(cuts[:-1], cuts[1:]):
            u, v = _key(a + t0 * d), _key(a + t1 * d)
            neighbours.setdefault(u, set()).add(v)
            neighbours.setdefault(v, set()).add(u)
    return neighbours


def _angle(u, v):
    return math.atan2(v[1] - u[1], v[0] - u[0])


def faces(walls):
    """Each face cycle as a list of (vertex, turn in degrees), walked with the face on the left."""
    nbrs = _graph(walls)
    unused = {(u, v) for u in nbrs for v in nbrs[u]}
    cycles = []
    while unused:
        start = edge = min(unused)
        cycle = []
        while True:
            unused.discard(edge)
            u, v = edge
            back = _angle(v, u)

            def clockwise_from_back(w):
                delta = (back - _angle(v, w)) % (2 * math.pi)
                return delta if delta > EPS else 2 * math.pi
            w = min(nbrs[v], key=clockwise_from_back)
            change = _angle(v, w) - _angle(u, v)
            turn = math.degrees(math.atan2(math.sin(change), math.cos(change)))
            if w == u:
                turn = -180.0          # round the tip of a wall, which is on the right
            cycle.append((v, turn))
            edge = (v, w)
            if edge == start:
                break
        cycles.append(cycle)
    return cycles


def _area(cycle):
    pts = [p for p, _ in cycle]
    return 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1]))


def _inside(point, cycle):
    x, y = point
    pts = [p for p, _ in cycle]
    inside = False
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def free_space_turns(world):
    """Turns (degrees) at the free space's corners round world.start, and the number of holes."""
    cycles = faces(world.walls)
    start = world.start[:2]
    outer = min((c for c in cycles if _area(c) > 0 and _inside(start, c)), key=_area)
    outer_vertices = {p for p, _ in outer}
    holes = [c for c in cycles if _area(c) < 0 and not ({p for p, _ in c} & outer_vertices)
             and _inside(tuple(np.mean([p for p, _ in c], axis=0)), outer)]
    turns = [t for c in [outer] + holes for _, t in c if abs(t) > 1e-6]
    return turns, len(holes)


def corner_counts(world):
    turns, holes = free_space_turns(world)
    counts = {}
    for t in turns:
        counts[round(t)] = counts.get(round(t), 0) + 1
    return counts, sum(turns), holes
