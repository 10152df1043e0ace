"""pymunk physics: the only module that imports pymunk.

Static geometry is the arena grid merged into few rectangles (plus exact circles
for forest trees); robots are dynamic circles with infinite moment of inertia, so
collisions push them around but never spin them. Each robot is pulled by a
kinematic control body through a pivot joint of limited force (as ARGoS's 2-D
engine drives its robots): the control body moves at the commanded velocity, and
a wall or another robot simply outpushes the joint, so even walls thinner than a
robot hold. Poses are read in bulk with ``pymunk.batch``.
"""
from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as batch

from buzzpy.sim.arena import Arena

ROBOT_MASS_KG = 0.54
DRIVE_FORCE_N = 12.0   # the most the wheels can push: 0.54 kg reaches 0.75 m/s in about 0.03 s


def merge_rectangles(grid: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Obstacle cells as (x0, y0, x1, y1) cell rectangles: runs along rows, then merged down columns."""
    rows, cols = grid.shape
    open_runs: dict[tuple[int, int], int] = {}   # (x0, x1) -> first row
    rects = []
    for y in range(rows + 1):
        runs = set()
        if y < rows:
            padded = np.concatenate(([False], grid[y], [False]))
            edges = np.flatnonzero(padded[1:] != padded[:-1])
            runs = {(int(edges[i]), int(edges[i + 1])) for i in range(0, len(edges), 2)}
        for run in list(open_runs):
            if run not in runs:
                rects.append((run[0], open_runs.pop(run), run[1], y))
        for run in runs:
            open_runs.setdefault(run, y)
    return rects


class Physics:
    def __init__(self, arena: Arena, radius_m: float, substeps: int = 5):
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.damping = 1.0
        self.substeps = substeps
        self.radius = radius_m
        self.bodies: list[pymunk.Body] = []
        self.controls: list[pymunk.Body] = []
        self._add_static(arena)
        self._fields = batch.BodyFields.BODY_ID | batch.BodyFields.POSITION | batch.BodyFields.ANGLE
        self._layout = batch.get_body_layout(self._fields)
        self._rows: np.ndarray | None = None    # where each robot's record sits in a batch read
        self._ids: np.ndarray | None = None

    def _add_static(self, arena: Arena) -> None:
        c = arena.cell_m
        static = self.space.static_body
        tree_cells = np.zeros_like(arena.grid)
        shapes = []
        for x, y, r in arena.cylinders:
            shapes.append(pymunk.Circle(static, r, (x, y)))
            ix0, iy0 = arena.cell_of(x - r, y - r)
            ix1, iy1 = arena.cell_of(x + r, y + r)
            tree_cells[iy0:iy1 + 1, ix0:ix1 + 1] = True
        # trees are exact circles; every other obstacle cell becomes part of a rectangle
        grid = arena.grid & ~(tree_cells & ~_border_mask(arena.grid))
        for x0, y0, x1, y1 in merge_rectangles(grid):
            shapes.append(pymunk.Poly(static, [(x0 * c, y0 * c), (x1 * c, y0 * c), (x1 * c, y1 * c), (x0 * c, y1 * c)]))
        for s in shapes:
            s.friction = 0.3
            s.elasticity = 0.0
        self.space.add(*shapes)
        self.static_shapes = len(shapes)

    def add_robot(self, x: float, y: float, yaw: float) -> int:
        body = pymunk.Body(ROBOT_MASS_KG, math.inf)
        body.position = (x, y)
        body.angle = yaw
        shape = pymunk.Circle(body, self.radius)
        shape.friction = 0.3
        shape.elasticity = 0.0
        control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        control.position = (x, y)
        joint = pymunk.PivotJoint(control, body, (0, 0), (0, 0))
        joint.max_bias = 0.0          # match velocities only; never yank the robot back to the control body
        joint.max_force = DRIVE_FORCE_N
        self.space.add(body, shape, control, joint)
        self.bodies.append(body)
        self.controls.append(control)
        self._rows = None
        return len(self.bodies) - 1

    def poses(self) -> np.ndarray:
        """[N, 3] array of x, y, yaw for the robots, in the order they were added."""
        n = len(self.bodies)
        if n == 0:
            return np.zeros((0, 3))
        buf = batch.Buffer()
        batch.get_space_bodies(self.space, self._fields, buf)
        ids = np.frombuffer(buf.int_buf(), dtype=np.int64)
        if self._rows is None or len(ids) != len(self._ids) or not np.array_equal(ids, self._ids):
            # records come in the space's own order (control bodies interleaved): find ours by id
            row_of = {int(body_id): row for row, body_id in enumerate(ids.tolist())}
            self._rows = np.array([row_of[b.id] for b in self.bodies])
            self._ids = ids.copy()
        data = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, self._layout.float_stride)
        return data[self._rows][:, [1, 2, 0]]  # packed as angle, x, y

    def drive(self, forward_mps: np.ndarray, turn_radps: np.ndarray, yaw: np.ndarray) -> None:
        """Command every robot's forward speed (along its heading) and turn rate."""
        vx = (forward_mps * np.cos(yaw)).tolist()
        vy = (forward_mps * np.sin(yaw)).tolist()
        for control, body, x, y, w in zip(self.controls, self.bodies, vx, vy, turn_radps.tolist()):
            control.velocity = (x, y)
            body.angular_velocity = w

    def advance(self, dt: float) -> None:
        h = dt / self.substeps
        for _ in range(self.substeps):
            self.space.step(h)


def _border_mask(grid: np.ndarray) -> np.ndarray:
    m = np.zeros_like(grid)
    m[0, :] = m[-1, :] = m[:, 0] = m[:, -1] = True
    return m
