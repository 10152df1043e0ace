"""How the replay page copes with a big run: 128 robots over 3 simulated hours.

A synthetic recording (robots on random walks in a 120 m arena, radio links within 10 m,
watched values changing every ~10 s, one message list per robot per step changing every
~5 s) written with the real RecordingWriter, then ``buzzpy view``'s page built from it and
opened in headless chromium, which times its own drawing.

    python bench/viewer_load.py [--robots 128] [--hours 3]

Prints the recording and page sizes, the time to build the page, the time until the page is
ready, and the time between painted frames while it plays at 100x (trails, links, robots,
timeline), with and without the map layer (the synthetic run has no maps: that line measures the layer's
bookkeeping only). Needs chromium and playwright (the test extra).
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from buzzpy.replay.format import CHUNK_STEPS, POSE_SCALE, RecordingWriter, read_recording  # noqa: E402
from buzzpy.replay.page import build_page  # noqa: E402


def synthetic(path: str, robots: int, steps: int, size_m: float = 120.0, seed: int = 1) -> None:
    rng = np.random.default_rng(seed)
    cells = int(size_m / 0.5)
    grid = np.zeros((cells, cells), dtype=bool)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = True
    header = {"scenario": {}, "step_hz": 10.0, "robot_radius_m": 0.0704, "comm_range_m": 10.0, "zone_m": 5.0,
              "arena": {"name": "synthetic", "size_m": size_m, "cell_m": 0.5, "shape": [cells, cells],
                        "grid": np.packbits(grid.ravel()).tobytes(), "home": [size_m / 2, size_m / 2],
                        "targets": [[size_m - 5, size_m - 5]]},
              "robots": [{"id": i, "kind": "guide" if i < 8 else "worker"} for i in range(robots)],
              "watched": ["state", "mission"], "maps": None}
    writer = RecordingWriter(path, header)
    pos = rng.uniform(10, size_m - 10, (robots, 2))
    yaw = rng.uniform(-np.pi, np.pi, robots)
    links: set[int] = set()
    events: dict[str, list] = {}
    poses = []
    for step in range(1, steps + 1):
        yaw += rng.normal(0, 0.1, robots)
        pos += 0.05 * np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
        np.clip(pos, 1, size_m - 1, out=pos)
        poses.append(np.round(np.column_stack([pos, (yaw + np.pi) % (2 * np.pi) - np.pi]) * POSE_SCALE)
                     .astype("<i2"))
        if step % 10 == 0:                                   # links, values and messages change now and then
            d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
            a, b = np.nonzero(np.triu(d <= 10.0, 1))
            now = set((a.astype(np.int64) << 16 | b).tolist())
            events.setdefault("links", []).append([step, np.array(sorted(now - links), dtype="<u4").tobytes(),
                                                   np.array(sorted(links - now), dtype="<u4").tobytes()])
            links = now
            for r in rng.choice(robots, robots // 10, replace=False).tolist():
                events.setdefault("values", []).append([step, r, 1, str(rng.choice(["search", "cleanup"]))])
            for r in rng.choice(robots, robots // 5, replace=False).tolist():
                events.setdefault("sent", []).append([step, r, [["broadcast", "pos", f"{{x: {step}, y: {r}}}"]]])
        if len(poses) == CHUNK_STEPS:
            writer.write({"chunk": step - CHUNK_STEPS + 1, "steps": CHUNK_STEPS, "poses": np.stack(poses).tobytes(),
                          **events})
            poses, events = [], {}
    writer.end({"status": "success", "reason": "synthetic"}, {"metrics": {}, "faults": []})
    writer.close()


# Play for 5 s of wall time, as a user does, and time the intervals between painted frames
# (a synchronous loop of draws would measure the canvas's deferred rasterising in bursts).
TIMING = """async (withMap) => {
  const p = window.buzzpyViewer.player;
  p.options.map = withMap ? "all" : "off";
  document.getElementById("speed").value = "100";
  const intervals = [];
  let last = null;
  await new Promise((done) => {
    const start = performance.now();
    const tick = (now) => {
      if (last !== null) intervals.push(now - last);
      last = now;
      if (now - start < 5000) requestAnimationFrame(tick); else done();
    };
    p.toggle();
    requestAnimationFrame(tick);
  });
  p.toggle();
  intervals.sort((a, b) => a - b);
  const mean = intervals.reduce((a, b) => a + b) / intervals.length;
  return [mean, intervals[Math.floor(0.95 * intervals.length)], intervals[intervals.length - 1]];
}"""


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", type=int, default=128)
    ap.add_argument("--hours", type=float, default=3.0)
    args = ap.parse_args()
    chromium = shutil.which("chromium")
    from playwright.sync_api import sync_playwright
    with tempfile.TemporaryDirectory() as tmp:
        rec_path, html_path = os.path.join(tmp, "big.bzr"), os.path.join(tmp, "big.html")
        steps = int(args.hours * 3600 * 10)
        t0 = time.perf_counter()
        synthetic(rec_path, args.robots, steps)
        t1 = time.perf_counter()
        html = build_page(read_recording(rec_path), "big")
        with open(html_path, "w") as f:
            f.write(html)
        t2 = time.perf_counter()
        print(f"{args.robots} robots, {steps} steps: recording {os.path.getsize(rec_path) / 1e6:.1f} MB "
              f"(written in {t1 - t0:.1f} s), page {len(html) / 1e6:.1f} MB (built in {t2 - t1:.1f} s)")
        if chromium is None:
            print("no chromium: page timings skipped")
            return 0
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=[
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"])
            page = browser.new_page(viewport={"width": 1300, "height": 950})
            t3 = time.perf_counter()
            page.goto("file://" + html_path)
            page.wait_for_function("window.buzzpyViewer.ready", timeout=300_000)
            print(f"page ready after {time.perf_counter() - t3:.1f} s")
            page.evaluate("window.buzzpyViewer.player.seek(10000)")
            for with_map in (False, True):
                mean, p95, worst = page.evaluate(TIMING, with_map)
                print(f"playing at 100x{' (map layer on)' if with_map else ''}: a frame every {mean:.1f} ms "
                      f"({1000 / mean:.0f} frames/s), 95th percentile {p95:.1f} ms, worst {worst:.1f} ms")
            browser.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
