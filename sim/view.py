"""Pictures of runs: a PNG of the arena with trajectories, and a GIF animation.

The only module that imports matplotlib (with the Agg backend, no display needed).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

COLOURS = {"guide": "tab:orange", "worker": "tab:blue"}


TRAIL_FRAMES = 30        # frames of fading trail behind each robot in the animation
LABEL_LIMIT = 64         # robots beyond this many are drawn without their ids


@dataclass
class FrameRecorder:
    """Reporter: robot positions and LED colours every ``every`` steps, for the animation."""

    every: int = 10
    times: list[float] = field(default_factory=list)
    positions: list[np.ndarray] = field(default_factory=list)
    leds: list[np.ndarray] = field(default_factory=list)

    def record(self, world) -> None:
        if world.steps % self.every == 0:
            self.times.append(world.time_s)
            self.positions.append(world.poses[:, :2].copy())
            self.leds.append(np.array([r.wheels.leds for r in world.robots], dtype=float).reshape(-1, 3))


def robot_colours(world, leds: np.ndarray) -> tuple[list, list]:
    """(face, edge) colours: a robot's LEDs where lit (SIM_API.md's set_leds), else its kind's
    colour; the edge always its kind's."""
    from matplotlib.colors import to_rgba
    edges = [to_rgba(COLOURS.get(r.kind.name, "k")) for r in world.robots]
    faces = [tuple(led / 255.0) + (1.0,) if led.any() else edge for led, edge in zip(leds, edges)]
    return faces, edges


def _label(ax, world, positions: np.ndarray) -> list:
    if len(world.robots) > LABEL_LIMIT:
        return []
    return [ax.text(x + 0.25, y + 0.25, str(r.rid), fontsize=6, zorder=4)
            for r, (x, y) in zip(world.robots, positions.tolist())]


def _figure(world, title: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    arena = world.arena
    size = arena.size_m
    fig, ax = plt.subplots(figsize=(7, 7), dpi=110)
    ax.imshow(arena.grid, origin="lower", extent=(0, size, 0, size), cmap="Greys", vmin=0, vmax=1.4,
              interpolation="nearest")
    hx, hy = arena.home
    ax.plot([hx], [hy], marker="s", color="tab:green", markersize=9, label="home", linestyle="none")
    for k, (tx, ty) in enumerate(arena.targets):
        ax.add_patch(plt.Circle((tx, ty), 5.0, color="tab:red", alpha=0.12))
        ax.plot([tx], [ty], marker="*", color="tab:red", markersize=14, linestyle="none",
                label="target" if k == 0 else None)
    ax.set_xlim(0, size)
    ax.set_ylim(0, size)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=9)
    return fig, ax, plt


def render_png(world, path: str, title: str = "") -> None:
    from buzzpy.sim.world import Trajectories
    fig, ax, plt = _figure(world, title)
    traj = next((r for r in world.reporters if isinstance(r, Trajectories)), None)
    if traj is not None and traj.positions:
        path_xy = np.stack(traj.positions)  # [T, N, 2]
        for r in world.robots:
            ax.plot(path_xy[:, r.index, 0], path_xy[:, r.index, 1], color=COLOURS.get(r.kind.name, "k"),
                    linewidth=0.6, alpha=0.6)
    faces, edges = robot_colours(world, np.array([r.wheels.leds for r in world.robots], dtype=float).reshape(-1, 3))
    for kind, colour in COLOURS.items():
        idx = [r.index for r in world.robots if r.kind.name == kind]
        if idx:
            ax.scatter(world.poses[idx, 0], world.poses[idx, 1], s=26, c=[faces[i] for i in idx],
                       edgecolors=colour, linewidths=1.2, zorder=3, label=f"{kind}s ({len(idx)})")
    _label(ax, world, world.poses[:, :2])
    # below the arena: a target may lie in any corner, and a legend inside would hide it
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=4, fontsize=7, frameon=False)
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def render_gif(world, frames: FrameRecorder, path: str, max_frames: int = 300) -> None:
    """One frame per recorded instant: robots in their LED colours with ids, and trails of the
    last ``TRAIL_FRAMES`` frames fading with age."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_rgba
    if not frames.positions:
        return
    fig, ax, plt = _figure(world, "")
    step = max(1, len(frames.positions) // max_frames)
    shown = list(range(0, len(frames.positions), step))
    kinds = np.array([to_rgba(COLOURS.get(r.kind.name, "k")) for r in world.robots])
    faces, edges = robot_colours(world, frames.leds[0])
    trails = LineCollection([], linewidths=0.9, zorder=2)
    ax.add_collection(trails)
    dots = ax.scatter(frames.positions[0][:, 0], frames.positions[0][:, 1], s=26, c=faces, edgecolors=edges,
                      linewidths=1.2, zorder=3)
    labels = _label(ax, world, frames.positions[0])

    def update(k):
        i = shown[k]
        first = max(0, i - TRAIL_FRAMES)
        segments, colours = [], []
        for j in range(first, i):
            age = (i - j) / TRAIL_FRAMES             # 0 newest .. 1 oldest
            starts, ends = frames.positions[j], frames.positions[j + 1]
            segments.extend(np.stack([starts, ends], axis=1))
            fade = kinds.copy()
            fade[:, 3] = 0.8 * (1.0 - age) + 0.05
            colours.extend(fade)
        trails.set_segments(segments)
        trails.set_color(colours)
        dots.set_offsets(frames.positions[i])
        dots.set_facecolors(robot_colours(world, frames.leds[i])[0])
        for text, (x, y) in zip(labels, frames.positions[i].tolist()):
            text.set_position((x + 0.25, y + 0.25))
        ax.set_title(f"{world.arena.name}, t = {frames.times[i]:.0f} s", fontsize=9)
        return (dots, trails, *labels)

    anim = FuncAnimation(fig, update, frames=len(shown), blit=False)
    anim.save(path, writer=PillowWriter(fps=10))
    plt.close(fig)
