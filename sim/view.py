"""Pictures of runs: a PNG of the arena with trajectories, and a GIF animation.

The only module that imports matplotlib (with the Agg backend, no display needed).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

COLOURS = {"guide": "tab:orange", "worker": "tab:blue"}


@dataclass
class FrameRecorder:
    """Reporter: robot positions every ``every`` steps, for the animation."""

    every: int = 10
    times: list[float] = field(default_factory=list)
    positions: list[np.ndarray] = field(default_factory=list)

    def record(self, world) -> None:
        if world.steps % self.every == 0:
            self.times.append(world.time_s)
            self.positions.append(world.poses[:, :2].copy())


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
    for kind, colour in COLOURS.items():
        idx = [r.index for r in world.robots if r.kind.name == kind]
        if idx:
            ax.scatter(world.poses[idx, 0], world.poses[idx, 1], s=22, color=colour, edgecolors="k",
                       linewidths=0.5, zorder=3, label=f"{kind}s ({len(idx)})")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def render_gif(world, frames: FrameRecorder, path: str, max_frames: int = 300) -> None:
    from matplotlib.animation import FuncAnimation, PillowWriter
    if not frames.positions:
        return
    fig, ax, plt = _figure(world, "")
    step = max(1, len(frames.positions) // max_frames)
    shown = list(range(0, len(frames.positions), step))
    colours = [COLOURS.get(r.kind.name, "k") for r in world.robots]
    dots = ax.scatter(frames.positions[0][:, 0], frames.positions[0][:, 1], s=22, c=colours, edgecolors="k",
                      linewidths=0.5, zorder=3)

    def update(k):
        i = shown[k]
        dots.set_offsets(frames.positions[i])
        ax.set_title(f"{world.arena.name}, t = {frames.times[i]:.0f} s", fontsize=9)
        return (dots,)

    anim = FuncAnimation(fig, update, frames=len(shown), blit=False)
    anim.save(path, writer=PillowWriter(fps=10))
    plt.close(fig)
