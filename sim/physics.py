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
        self._direct_step = _chipmunk_step(self.space)   # (step, space) or None: see advance
        self.radius = radius_m
        self.bodies: list[pymunk.Body] = []
        self.controls: list[pymunk.Body] = []
        self._add_static(arena)
        self._fields = batch.BodyFields.BODY_ID | batch.BodyFields.POSITION | batch.BodyFields.ANGLE
        self._layout = batch.get_body_layout(self._fields)
        self._motion = batch.BodyFields.VELOCITY | batch.BodyFields.ANGULAR_VELOCITY
        layout = batch.get_body_layout(self._motion)
        self._motion_stride = layout.float_stride
        self._velocity_col = layout[batch.BodyFields.VELOCITY][0]
        self._turn_col = layout[batch.BodyFields.ANGULAR_VELOCITY][0]
        # Batch reads and writes list every body in the space's own order (robots and their
        # control bodies interleaved, then the static body): where ours are, by id.
        self._ids: bytes | None = None
        self._rows: np.ndarray | None = None          # robot bodies
        self._control_rows: np.ndarray | None = None  # their control bodies
        self._pose_cells: np.ndarray | None = None    # flat indices of x, y, angle in a pose read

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
        self._ids = None
        return len(self.bodies) - 1

    def _locate(self, ids: bytes) -> None:
        """Find our bodies in the order of a batch read whose BODY_ID column is ``ids``."""
        row_of = {body_id: row for row, body_id in enumerate(np.frombuffer(ids, dtype=np.int64).tolist())}
        self._rows = np.array([row_of[b.id] for b in self.bodies], dtype=np.int64)
        self._control_rows = np.array([row_of[c.id] for c in self.controls], dtype=np.int64)
        layout = self._layout
        x, angle = layout[batch.BodyFields.POSITION][0], layout[batch.BodyFields.ANGLE][0]
        columns = np.array([x, x + 1, angle])
        self._pose_cells = (self._rows[:, None] * layout.float_stride + columns[None, :]).ravel()
        self._ids = ids

    def poses(self) -> np.ndarray:
        """[N, 3] array of x, y, yaw for the robots, in the order they were added."""
        n = len(self.bodies)
        if n == 0:
            return np.zeros((0, 3))
        buf = batch.Buffer()
        batch.get_space_bodies(self.space, self._fields, buf)
        ids = bytes(buf.int_buf())
        if ids != self._ids:
            self._locate(ids)
        data = np.frombuffer(buf.float_buf(), dtype=np.float64)
        return data.take(self._pose_cells).reshape(n, 3)

    def drive(self, forward_mps: np.ndarray, turn_radps: np.ndarray, yaw: np.ndarray) -> None:
        """Command every robot's forward speed (along its heading) and turn rate.

        One batch read and write for all bodies: the control bodies get the velocity, the
        robots the turn rate, and every other value is written back as it was read."""
        if not self.bodies:
            return
        if self._ids is None:
            self.poses()
        buf = batch.Buffer()
        batch.get_space_bodies(self.space, self._motion, buf)
        motion = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, self._motion_stride).copy()
        vx = self._velocity_col
        motion[self._control_rows, vx] = forward_mps * np.cos(yaw)
        motion[self._control_rows, vx + 1] = forward_mps * np.sin(yaw)
        motion[self._rows, self._turn_col] = turn_radps
        update = batch.Buffer()
        update.set_float_buf(motion.tobytes())
        batch.set_space_bodies(self.space, self._motion, update)

    def advance(self, dt: float) -> None:
        """``substeps`` steps of the space. pymunk's ``Space.step`` does its bookkeeping
        (bodies added or removed, post-step callbacks) around chipmunk's step; nothing here
        adds, removes or calls back during a step, so the substeps after the first call
        chipmunk's step directly: the same computation, without the bookkeeping's cost
        (about a third of the physics for a dozen robots)."""
        h = dt / self.substeps
        self.space.step(h)
        if self._direct_step is None:          # a pymunk without these internals
            for _ in range(self.substeps - 1):
                self.space.step(h)
            return
        step, space = self._direct_step
        for _ in range(self.substeps - 1):
            step(space, h)


def _chipmunk_step(space: pymunk.Space):
    """(chipmunk's own space step, the space's chipmunk handle), as pymunk's ``Space.step``
    calls it, or None if this pymunk does not have them."""
    try:
        from pymunk._chipmunk_cffi import lib
    except ImportError:
        return None
    step, handle = getattr(lib, "cpSpaceStep", None), getattr(space, "_space", None)
    return None if step is None or handle is None else (step, handle)


def _border_mask(grid: np.ndarray) -> np.ndarray:
    m = np.zeros_like(grid)
    m[0, :] = m[-1, :] = m[:, 0] = m[:, -1] = True
    return m
