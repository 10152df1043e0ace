"""Shortest paths on a grid: a Dijkstra cost field from a start, and paths read off it.

Blocked cells (obstacles inflated by the robot's radius and a margin) cannot be
entered; moves are 8-connected without cutting corners; diagonal steps cost sqrt(2).
One field serves many queries: the cost to every frontier, and the path to any goal.

Entering a cell costs the move plus the cell's price, added first (``move + price``) and
then to the cost so far: scipy's compiled Dijkstra adds edge weights that way, so with or
without scipy a field is the same to the bit. The field is the one fixed point of "a
cell's cost is the least, over the cells a move leads from, of their cost + (move +
price)" (every move adds at least 1), which every correct search order reaches.
"""
from __future__ import annotations

import heapq
import math
from array import array

import numpy as np

try:                                     # a guide's frontier choice, 4-5x faster compiled
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra as compiled_dijkstra
except ImportError:                      # a robot's host without scipy plans in Python
    compiled_dijkstra = None

SQRT2 = math.sqrt(2.0)
STEPS = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
         (1, 1, SQRT2), (1, -1, SQRT2), (-1, 1, SQRT2), (-1, -1, SQRT2)]


def inflate(blocked: np.ndarray, cells: int) -> np.ndarray:
    """Grow obstacles by ``cells`` in every direction (a square structuring element)."""
    out = blocked.copy()
    for _ in range(cells):          # one pass along rows, one along columns: a square
        grown = out.copy()
        grown[1:, :] |= out[:-1, :]
        grown[:-1, :] |= out[1:, :]
        out = grown.copy()
        out[:, 1:] |= grown[:, :-1]
        out[:, :-1] |= grown[:, 1:]
    return out


def _prepare(blocked: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    sx, sy = start
    if blocked[max(sy - 1, 0):sy + 2, max(sx - 1, 0):sx + 2].any():
        blocked = blocked.copy()   # a robot standing on or beside an inflated cell may still leave it
        blocked[max(sy - 1, 0):sy + 2, max(sx - 1, 0):sx + 2] = False
    return blocked


def _search(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int] | None,
            extra_cost: np.ndarray | None) -> np.ndarray:
    """Dijkstra (no goal) or A* with the octile heuristic (goal), on the smallest window of
    the grid that holds every open cell: a guide's map of a 120 m arena has 360,000 cells,
    of which it has seen a few thousand, and blocked cells outside the window change nothing."""
    blocked = _prepare(blocked, start)
    rows, cols = blocked.shape
    open_rows = np.flatnonzero(~blocked.all(axis=1))
    open_cols = np.flatnonzero(~blocked.all(axis=0))
    # the start is open; Python ints, since numpy's would slow every index of the search
    r0, r1, c0, c1 = int(open_rows[0]), int(open_rows[-1]) + 1, int(open_cols[0]), int(open_cols[-1]) + 1
    window = (slice(r0, r1), slice(c0, c1))
    extra = extra_cost[window] if extra_cost is not None else None
    local_goal = (goal[0] - c0, goal[1] - r0) if goal is not None else None
    dist = _search_window(blocked[window], (start[0] - c0, start[1] - r0), local_goal, extra)
    if dist.shape == blocked.shape:
        return dist
    field_ = np.full(blocked.shape, math.inf)
    field_[window] = dist
    return field_


def _search_window(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int] | None,
                   extra_cost: np.ndarray | None) -> np.ndarray:
    """The search itself, on flat indices of the grid padded with a blocked border (so that
    neighbours never leave it). Flat indices order cells as (y, x) do in any window, so the
    heap breaks ties alike whatever the window."""
    rows, cols = blocked.shape
    padded = np.ones((rows + 2, cols + 2), dtype=bool)
    padded[1:-1, 1:-1] = blocked
    w = cols + 2
    price = np.zeros((rows + 2, cols + 2))
    if extra_cost is not None:
        price[1:-1, 1:-1] = extra_cost
    s = (start[1] + 1) * w + start[0] + 1
    if goal is None and compiled_dijkstra is not None:
        dist = _compiled_field(padded.ravel(), price.ravel(), w, s)
    else:
        dist = _python_search(padded, price, s, None if goal is None else (goal[1] + 1) * w + goal[0] + 1)
    return dist.reshape(rows + 2, cols + 2)[1:-1, 1:-1]


def _moves(w: int) -> list[tuple[int, float, tuple[int, int] | None]]:
    """The eight moves on flat indices of a grid ``w`` cells wide: (offset, length, the two
    cells beside a diagonal, which must both be open: no corner cutting)."""
    return [(1, 1.0, None), (-1, 1.0, None), (w, 1.0, None), (-w, 1.0, None),
            (w + 1, SQRT2, (1, w)), (w - 1, SQRT2, (-1, w)), (1 - w, SQRT2, (1, -w)), (-1 - w, SQRT2, (-1, -w))]


def _compiled_field(block: np.ndarray, price: np.ndarray, w: int, s: int) -> np.ndarray:
    """Every cell's cost by scipy's Dijkstra, on a graph of the open cells alone (a guide's
    map is mostly blocked or unknown). Each cell has a row of eight edges, one a move, which
    weighs the move + the price of its end; a move that is not open is an edge to the cell
    itself of infinite weight, so the rows are laid out without sorting."""
    open_ = ~block
    cells = np.flatnonzero(open_)
    n = len(cells)
    index = np.zeros(block.size, dtype=np.int32)
    index[cells] = np.arange(n, dtype=np.int32)
    itself = np.arange(n, dtype=np.int32)
    targets = np.empty((8, n), dtype=np.int32)       # a row a move; transposed below
    weights = np.empty((8, n))
    for slot, (offset, length, beside) in enumerate(_moves(w)):
        ends = cells + offset
        ok = open_[ends]
        if beside is not None:
            ok &= open_[cells + beside[0]] & open_[cells + beside[1]]
        targets[slot] = np.where(ok, index[ends], itself)
        weights[slot] = np.where(ok, length + price[ends], math.inf)
    targets, weights = targets.T.ravel(), weights.T.ravel()
    graph = csr_matrix((weights, targets, np.arange(0, 8 * n + 1, 8, dtype=np.int32)), shape=(n, n))
    dist = np.full(block.size, math.inf)
    dist[cells] = compiled_dijkstra(graph, directed=True, indices=int(index[s]))
    return dist


def _python_search(padded: np.ndarray, price: np.ndarray, s: int, g: int | None) -> np.ndarray:
    """Dijkstra (no goal ``g``) or A* in Python, on lists: what a list index costs is what
    the inner loops are made of."""
    w = padded.shape[1]
    block = padded.ravel().tolist()
    straight = array("d", (1.0 + price).ravel().tobytes())   # move + price, as the compiled search adds
    diagonal = array("d", (SQRT2 + price).ravel().tobytes())
    dist = [math.inf] * len(block)
    dist[s] = 0.0
    if g is None:
        _dijkstra(block, straight, diagonal, w, s, dist)
    elif not _closed_off(block, w, s, g):
        _astar(block, straight, diagonal, w, s, g, dist)
    return np.fromiter(dist, dtype=float, count=len(dist))


def _dijkstra(block: list, straight: array, diagonal: array, w: int, s: int, dist: list) -> None:
    """Every cell's cost into ``dist``. Written out move by move, the four straight moves'
    open cells reused by the diagonals: without scipy this loop is most of a guide's
    planning time."""
    heap = [(0.0, s)]
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        c, i = pop(heap)
        if c > dist[i]:
            continue
        j = i + 1
        east = not block[j]
        if east:
            nc = c + straight[j]
            if nc < dist[j]:
                dist[j] = nc
                push(heap, (nc, j))
        j = i - 1
        west = not block[j]
        if west:
            nc = c + straight[j]
            if nc < dist[j]:
                dist[j] = nc
                push(heap, (nc, j))
        j = i + w
        north = not block[j]
        if north:
            nc = c + straight[j]
            if nc < dist[j]:
                dist[j] = nc
                push(heap, (nc, j))
        j = i - w
        south = not block[j]
        if south:
            nc = c + straight[j]
            if nc < dist[j]:
                dist[j] = nc
                push(heap, (nc, j))
        # a diagonal step needs both cells beside it open: no corner cutting
        if north:
            j = i + w + 1
            if east and not block[j]:
                nc = c + diagonal[j]
                if nc < dist[j]:
                    dist[j] = nc
                    push(heap, (nc, j))
            j = i + w - 1
            if west and not block[j]:
                nc = c + diagonal[j]
                if nc < dist[j]:
                    dist[j] = nc
                    push(heap, (nc, j))
        if south:
            j = i - w + 1
            if east and not block[j]:
                nc = c + diagonal[j]
                if nc < dist[j]:
                    dist[j] = nc
                    push(heap, (nc, j))
            j = i - w - 1
            if west and not block[j]:
                nc = c + diagonal[j]
                if nc < dist[j]:
                    dist[j] = nc
                    push(heap, (nc, j))


# A goal whose open region holds no more than this many cells is checked for a way to the
# start before A* searches (``_closed_off``).
CLOSED_OFF_CELLS = 400


def _closed_off(block: list, w: int, s: int, g: int) -> bool:
    """True when no way leads from ``s`` to ``g``, found out from the goal's side: the goal
    is blocked, or its open region is small and closed off. A* finds that only once it has
    searched everything it can reach from the start, the whole map; a guide waiting at a
    crowded home, whose map closed its goal off in a region of a few dozen cells, asked for
    a way home every step, and those failing searches were 40 % of a failing run's time
    (street seed 2, 10 guides). The goal's region is flooded like ``sim.arena``'s
    ``reachable_from``, but on the search's flat cells and stopped at a bound.
    A diagonal step needs both cells beside it open, so the 8-connected moves join exactly
    the cells that the four straight moves do. False when undecided (a larger region)."""
    if g == s:
        return False
    if block[g]:
        return True
    seen, todo = {g}, [g]
    while todo:
        i = todo.pop()
        for j in (i + 1, i - 1, i + w, i - w):
            if j == s:
                return False
            if not block[j] and j not in seen:
                if len(seen) >= CLOSED_OFF_CELLS:
                    return False
                seen.add(j)
                todo.append(j)
    return True


def _astar(block: list, straight: array, diagonal: array, w: int, s: int, g: int, dist: list) -> None:
    """Costs into ``dist`` until the goal cell ``g`` is settled, with the octile heuristic."""
    gx, gy = g % w, g // w

    def h(i: int) -> float:
        dx, dy = abs(i % w - gx), abs(i // w - gy)
        return (dx + dy) + (SQRT2 - 2) * min(dx, dy)

    moves = _moves(w)
    straight_steps = tuple(offset for offset, _, beside in moves if beside is None)
    diagonal_steps = tuple((offset, *beside) for offset, _, beside in moves if beside is not None)
    heap = [(h(s), 0.0, s)]
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        _, c, i = pop(heap)
        if c > dist[i]:
            continue
        if i == g:
            break
        for step in straight_steps:
            j = i + step
            if not block[j]:
                nc = c + straight[j]
                if nc < dist[j]:
                    dist[j] = nc
                    push(heap, (nc + h(j), nc, j))
        for step, a, b in diagonal_steps:
            j = i + step
            if not block[j] and not block[i + a] and not block[i + b]:   # no corner cutting
                nc = c + diagonal[j]
                if nc < dist[j]:
                    dist[j] = nc
                    push(heap, (nc + h(j), nc, j))


def cost_field(blocked: np.ndarray, start: tuple[int, int], extra_cost: np.ndarray | None = None) -> np.ndarray:
    """Path cost (in cells) from ``start`` (ix, iy) to every cell; inf where unreachable.

    ``extra_cost`` adds a per-cell price for entering it (e.g. unknown cells).
    """
    return _search(blocked, start, None, extra_cost)


def astar_field(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
                extra_cost: np.ndarray | None = None) -> np.ndarray:
    """Like ``cost_field`` but stops once ``goal`` is settled (A*): enough for ``path_to(goal)``."""
    return _search(blocked, start, goal, extra_cost)


def path_to(field: np.ndarray, goal: tuple[int, int]) -> list[tuple[int, int]] | None:
    """The cells from the field's start to ``goal`` (descending the cost field), or None.

    With an A* field, only the cells A* settled are exact; descending from the goal stays
    among them because every cell on the way has a smaller, settled cost."""
    gx, gy = goal
    if not math.isfinite(field[gy, gx]):
        return None
    rows, cols = field.shape
    path = [(gx, gy)]
    x, y = gx, gy
    while field[y, x] > 0:
        best = None
        for dx, dy, step in STEPS:
            nx, ny = x + dx, y + dy
            if 0 <= nx < cols and 0 <= ny < rows and field[ny, nx] < field[y, x]:
                if best is None or field[ny, nx] < field[best[1], best[0]]:
                    best = (nx, ny)
        if best is None:
            return None
        x, y = best
        path.append(best)
    path.reverse()
    return path


def shortcut(path: list[tuple[int, int]], blocked: np.ndarray, keep_clear: bool = False) -> list[tuple[int, int]]:
    """Fewer waypoints: drop those a straight, unblocked line can skip.

    With ``keep_clear``, ``blocked`` marks cells a shortcut should stay out of (near walls)
    although the path itself may pass them: a straight line may then cross only the
    blocked cells that the path crosses between the same two waypoints."""
    if len(path) <= 2:
        return path
    xy = np.asarray(path, dtype=float)
    index = None
    if keep_clear:
        if len(set(path)) < len(path):
            return shortcut_line_by_line(path, blocked, keep_clear)
        index = np.full(blocked.shape, -1, dtype=np.int64)     # cell -> its place on the path
        index[xy[:, 1].astype(np.int64), xy[:, 0].astype(np.int64)] = np.arange(len(path))
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        i = _farthest_clear(xy, i, blocked, index)
        out.append(path[i])
    return out


def shortcut_line_by_line(path: list[tuple[int, int]], blocked: np.ndarray,
                          keep_clear: bool = False) -> list[tuple[int, int]]:
    """``shortcut`` as it is defined: from each waypoint, the farthest clear line, the lines
    tried one by one. ``shortcut`` gives the same faster; it uses this for a path that visits
    a cell twice with ``keep_clear`` (no shortest path does)."""
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not clear_line(path[i], path[j], blocked, path[i:j + 1] if keep_clear else None):
            j -= 1
        out.append(path[j])
        i = j
    return out


# Samples of each line that ``shortcut`` looks at first, evenly spread (ends included): in a
# maze most lines from a waypoint cross a wall, and a few samples show it for all of them in
# one numpy pass. The lines that pass are then sampled in full, farthest first, this many at
# a time.
FIRST_LOOK_SAMPLES = 9
LINES_AT_ONCE = 48


def _farthest_clear(xy: np.ndarray, i: int, blocked: np.ndarray, index: np.ndarray | None) -> int:
    """The largest j > i + 1 for which ``clear_line(path[i], path[j], blocked, allowed)`` holds,
    else i + 1. ``index`` (keep_clear) gives each cell's place on the path: a blocked cell is
    then allowed if it lies on the path between i and j. A line is clear when none of its
    samples is blocked, so one blocked sample among the first few rules it out exactly."""
    ends = np.arange(len(xy) - 1, i + 1, -1)                          # farthest first
    if len(ends) == 0:
        return i + 1
    counts = _sample_counts(xy[i], xy[ends])
    first = np.rint(np.linspace(0.0, 1.0, FIRST_LOOK_SAMPLES)[None, :] * (counts - 1)[:, None])
    maybe = ~_crossed(xy, i, ends, counts, first, blocked, index)
    ends, counts = ends[maybe], counts[maybe]
    for lo in range(0, len(ends), LINES_AT_ONCE):
        batch, n = ends[lo:lo + LINES_AT_ONCE], counts[lo:lo + LINES_AT_ONCE]
        every = np.arange(int(n.max()), dtype=float)[None, :]
        clear = np.flatnonzero(~_crossed(xy, i, batch, n, every, blocked, index))
        if len(clear):
            return int(batch[clear[0]])
    return i + 1


def _sample_counts(a: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """How many samples ``clear_line`` takes on each line from ``a``: two per cell of its
    longer side, plus one."""
    return np.abs(ends - a).max(axis=1).astype(np.int64) * 2 + 1


def _crossed(xy: np.ndarray, i: int, ends: np.ndarray, counts: np.ndarray, k: np.ndarray,
             blocked: np.ndarray, index: np.ndarray | None) -> np.ndarray:
    """For each line from path[i] to path[end]: whether its samples number ``k`` ([J, K], in
    0..count - 1; those past a line's count are not looked at) include a blocked cell that
    is not allowed. Sample k is ``_evenly``'s value, computed the same way: k * step + start,
    and the last one the end itself."""
    a, b = xy[i], xy[ends]
    step = (b - a) / np.maximum(counts - 1, 1)[:, None]
    last = k == (counts - 1)[:, None]
    inside = k < counts[:, None]
    cells = []
    for axis in (0, 1):
        values = k * step[:, axis, None] + a[axis]
        values = np.where(last, b[:, axis, None], values)
        values = np.where(inside, values, a[axis])
        cells.append(values.round().astype(np.int64))
    xs, ys = cells
    hit = blocked[ys, xs] & inside
    if index is not None:
        place = index[ys, xs]
        hit &= (place < i) | (place > ends[:, None])
    return hit.any(axis=1)


def clear_line(a: tuple[int, int], b: tuple[int, int], blocked: np.ndarray, allowed=None) -> bool:
    """Whether the straight line between two cells crosses no blocked cell (but those in ``allowed``)."""
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 1
    xs = _evenly(a[0], b[0], n).round().astype(int)
    ys = _evenly(a[1], b[1], n).round().astype(int)
    hit = blocked[ys, xs]
    if not hit.any():
        return True
    if allowed is None:
        return False
    on_path = set(allowed)
    return all((int(x), int(y)) in on_path for x, y in zip(xs[hit], ys[hit]))


def _evenly(start: float, stop: float, n: int) -> np.ndarray:
    """``np.linspace(start, stop, n)``, value for value (its steps are ``arange(n) * step +
    start`` with the last one ``stop``), without the checks that make it cost four times as
    much: ``shortcut`` draws hundreds of lines for a path."""
    if n == 1:
        return np.array([float(start)])
    values = np.arange(n, dtype=float) * ((stop - start) / (n - 1)) + start
    values[-1] = stop
    return values


def nearest_open(blocked: np.ndarray, cell: tuple[int, int], radius: int,
                 walls: np.ndarray | None = None) -> tuple[int, int] | None:
    """The unblocked cell nearest ``cell`` within ``radius`` cells (itself if open), or None.
    A destination against a wall lies inside the inflated wall; this is where to go instead.

    With ``walls`` (the map's walls themselves), only a cell with no wall between it and
    ``cell`` will do: beside a thin maze wall the nearest open cell is often on its far side,
    a long way round, and a guide that stopped there counted itself home across the wall
    (MovingAI maze seed 4: the chain's first worker, inside the home pocket, could not follow
    its leader). A destination inside a wall is seen from nowhere; then the nearest will do."""
    x, y = cell
    if not blocked[y, x]:
        return cell
    in_view = None if walls is None or walls[y, x] else (lambda candidate: clear_line(candidate, cell, walls))
    return _nearest_where(lambda window: ~blocked[window], blocked.shape, cell, radius, accept=in_view)


def nearest_reached(field: np.ndarray, cell: tuple[int, int], radius: int,
                    among: np.ndarray) -> tuple[int, int] | None:
    """``cell`` if a cost field reaches it, else the cell nearest it within ``radius`` cells
    that the field reaches and ``among`` allows, or None."""
    x, y = cell
    if np.isfinite(field[y, x]):
        return cell
    return _nearest_where(lambda window: np.isfinite(field[window]) & among[window], field.shape, cell, radius)


def _nearest_where(allowed, shape: tuple[int, int], cell: tuple[int, int], radius: int,
                   accept=None) -> tuple[int, int] | None:
    """The cell nearest ``cell`` within ``radius`` cells where ``allowed(window)`` (a bool
    array for a window of the grid: only the window is ever looked at) is True, or None.
    With ``accept``, the nearest such cell that ``accept((ix, iy))`` also takes (tried
    nearest first; ties in the same order as without it)."""
    x, y = cell
    rows, cols = shape
    x0, y0 = max(x - radius, 0), max(y - radius, 0)
    ys, xs = np.nonzero(allowed((slice(y0, min(y + radius + 1, rows)), slice(x0, min(x + radius + 1, cols)))))
    if len(xs) == 0:
        return None
    distances = (xs + x0 - x) ** 2 + (ys + y0 - y) ** 2
    if accept is None:
        k = int(np.argmin(distances))
        return int(xs[k] + x0), int(ys[k] + y0)
    for k in np.argsort(distances, kind="stable"):
        candidate = int(xs[k] + x0), int(ys[k] + y0)
        if accept(candidate):
            return candidate
    return None
