"""Ground-truth clearance: the distance from the robot's body to the walls, for evaluation only.

The controller never sees this (it has the rangers and odometry); tests and
experiments measure with it what the controller achieved. The body is the
footprint rectangle (robot length x width) at a ground-truth pose; a wall piece
is a segment of the wall's thickness (as the simulator builds it). The distance
is exact: the nearest of the rectangle's corners to the segment and of the
segment's ends to the rectangle, or 0 where the segment crosses the rectangle,
less half the wall's thickness (< 0: overlapping).
"""
import numpy as np


def wall_segments(walls) -> np.ndarray:
    """(M, 5): x0, y0, x1, y1, half thickness of every straight piece of the walls."""
    rows = [np.column_stack([w.segments(), np.full(len(w.segments()), w.thickness / 2.0)])
            for w in walls]
    return np.vstack(rows) if rows else np.zeros((0, 5))


def _point_segment(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    return np.hypot(px - (ax + t * dx), py - (ay + t * dy))


def _point_box(px, py, hl, hw):
    return np.hypot(np.maximum(np.abs(px) - hl, 0.0), np.maximum(np.abs(py) - hw, 0.0))


def _crosses_box(ax, ay, bx, by, hl, hw):
    """Whether the segment a-b meets the box [-hl, hl] x [-hw, hw] (Liang-Barsky clipping)."""
    dx, dy = bx - ax, by - ay
    lo, hi = np.zeros(np.shape(ax)), np.ones(np.shape(ax))
    ok = np.ones(np.shape(ax), dtype=bool)
    for p, q in ((-dx, ax + hl), (dx, hl - ax), (-dy, ay + hw), (dy, hw - ay)):
        parallel = p == 0.0
        ok &= ~(parallel & (q < 0.0))
        with np.errstate(divide='ignore', invalid='ignore'):
            r = np.where(parallel, 0.0, q / np.where(parallel, 1.0, p))
        lo = np.where(~parallel & (p < 0.0), np.maximum(lo, r), lo)
        hi = np.where(~parallel & (p > 0.0), np.minimum(hi, r), hi)
    return ok & (lo <= hi)


def clearances(poses, robot, segments) -> np.ndarray:
    """(P, M): the distance from the body at each pose (P, 3: x, y, yaw) to each segment (M, 5)."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    segments = np.asarray(segments, dtype=float)
    hl, hw = robot.length / 2.0, robot.width / 2.0
    x, y, yaw = (poses[:, i][:, None] for i in range(3))
    c, s = np.cos(yaw), np.sin(yaw)

    def local(px, py):                       # world -> body frame of each pose, (P, M)
        dx, dy = px[None, :] - x, py[None, :] - y
        return c * dx + s * dy, -s * dx + c * dy
    ax, ay = local(segments[:, 0], segments[:, 1])
    bx, by = local(segments[:, 2], segments[:, 3])
    d = np.minimum(_point_box(ax, ay, hl, hw), _point_box(bx, by, hl, hw))
    for cx, cy in ((hl, hw), (hl, -hw), (-hl, hw), (-hl, -hw)):
        d = np.minimum(d, _point_segment(cx, cy, ax, ay, bx, by))
    d = np.where(_crosses_box(ax, ay, bx, by, hl, hw), 0.0, d)
    return d - segments[None, :, 4]


def clearance(poses, robot, walls) -> np.ndarray:
    """(P,): the distance from the body at each pose to the nearest wall."""
    return clearances(poses, robot, wall_segments(walls)).min(axis=1)
