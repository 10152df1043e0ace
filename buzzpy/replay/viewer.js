"use strict";
// The replay viewer: reads the run block of this page (buzzpy/replay/page.py), draws frame
// by frame, and shows a clicked robot's recorded state. No libraries, no server.

const KIND_COLOURS = { guide: "#e67e22", worker: "#2f6db5" };
const MAP_COLOURS = [null, [80, 170, 90, 70], [150, 40, 40, 170]];   // unknown, free, occupied
const TRAIL_SECONDS = 30;
const PHASE_COLOURS = ["#9ecae1", "#fdae6b", "#a1d99b", "#bcbddc", "#fc9272", "#d9d9d9", "#fdd0a2", "#c7e9c0"];

// ------------------------------------------------------------------ data
async function unpack(text) {
  const bytes = Uint8Array.from(atob(text.trim()), (c) => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  const buffer = await new Response(stream).arrayBuffer();
  const length = new DataView(buffer).getUint32(0, true);
  const meta = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, length)));
  const base = 4 + length;
  const types = { u1: Uint8Array, i2: Int16Array, u4: Uint32Array };
  meta.arrays = {};
  for (const [name, [offset, dtype, count]] of Object.entries(meta.blobs)) {
    meta.arrays[name] = new types[dtype](buffer, base + offset, count);
  }
  return meta;
}

// Change lists ([step, robot, ...]) split by robot, so a robot's state at a step is a binary search.
function byRobot(events, robots) {
  const lists = Array.from({ length: robots }, () => []);
  for (const e of events) lists[e[1]].push(e);
  return lists;
}

function lastAtOrBefore(list, step) {          // index of the last event with e[0] <= step, or -1
  let lo = 0, hi = list.length - 1, found = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (list[mid][0] <= step) { found = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return found;
}

class Run {
  constructor(meta) {
    this.meta = meta;
    this.header = meta.header;
    this.robots = this.header.robots;
    this.n = this.robots.length;
    this.frames = meta.frames;                     // the step shown at each frame
    this.poses = meta.arrays.poses;                // [frame, robot, 3] int16
    this.scale = meta.pose_scale;
    this.hz = this.header.step_hz;
    const ev = meta.events;
    this.values = byRobot(ev.values, this.n);
    this.leds = byRobot(ev.leds, this.n);
    this.logs = byRobot(ev.logs, this.n);
    this.sent = byRobot(ev.sent, this.n);
    this.stig = byRobot(ev.stig, this.n);
    this.linkCache = { frame: -1, set: new Set() };
    this.maps = new MapLayers(this);
  }
  time(frame) { return this.frames[frame] / this.hz; }
  pose(frame, i) {
    const k = (frame * this.n + i) * 3, p = this.poses, s = this.scale;
    return [p[k] / s[0], p[k + 1] / s[1], p[k + 2] / s[2]];
  }
  led(frame, i) {                                  // [step, robot, r, g, b] of the LEDs then, or null
    const list = this.leds[i], k = lastAtOrBefore(list, this.frames[frame]);
    return k < 0 ? null : list[k];
  }
  // The radio links at a frame: the last full set, then the frames' deltas up to this one.
  links(frame) {
    const cache = this.linkCache;
    if (cache.frame === frame) return cache.set;
    const a = this.meta.arrays, keyEvery = 50;
    let start = cache.frame;
    let set = cache.set;
    if (!(start >= 0 && start < frame && frame - start < keyEvery)) {
      const key = Math.floor(frame / keyEvery);
      const [offset, count] = [a.link_keys[2 * key], a.link_keys[2 * key + 1]];
      set = new Set(a.link_data.subarray(offset, offset + count));
      start = key * keyEvery;
    } else {
      set = new Set(set);
    }
    for (let f = start + 1; f <= frame; f++) {
      const offset = a.link_frames[3 * f], added = a.link_frames[3 * f + 1], removed = a.link_frames[3 * f + 2];
      for (let k = 0; k < added; k++) set.add(a.link_data[offset + k]);
      for (let k = 0; k < removed; k++) set.delete(a.link_data[offset + added + k]);
    }
    this.linkCache = { frame, set };
    return set;
  }
  watched(i, step) {
    const out = this.header.watched.map((name) => ({ name, value: undefined, since: null }));
    const list = this.values[i];
    for (let k = lastAtOrBefore(list, step); k >= 0; k--) {
      const [s, , key, value] = list[k];
      if (out[key].since === null) { out[key].value = value; out[key].since = s; }
      if (out.every((o) => o.since !== null)) break;
    }
    return out;
  }
  recent(list, step, count) {
    const k = lastAtOrBefore(list, step);
    return k < 0 ? [] : list.slice(Math.max(0, k - count + 1), k + 1).reverse();
  }
  stigmergy(i, step) {                              // the latest entry per (stigmergy, key)
    const list = this.stig[i], latest = new Map();
    const end = lastAtOrBefore(list, step);
    for (let k = 0; k <= end; k++) latest.set(list[k][2] + "." + list[k][3], list[k]);
    return [...latest.values()].sort((a, b) => a[2] - b[2] || String(a[3]).localeCompare(String(b[3])));
  }
}

// Guides' maps, rebuilt from their recorded changes (forward as the run plays, from the start on a jump back).
class MapLayers {
  constructor(run) {
    this.run = run;
    this.info = run.header.maps;
    this.index = run.meta.maps;
    this.guides = [...new Set(this.index.map((e) => e[1]))].sort((a, b) => a - b);
    this.reset();
  }
  reset() {
    const cells = this.info ? this.info.shape[0] * this.info.shape[1] : 0;
    this.grids = new Map(this.guides.map((g) => [g, new Uint8Array(cells)]));
    this.applied = 0;
    this.version = 0;
  }
  advance(step) {
    if (this.applied > 0 && this.index[this.applied - 1][0] > step) this.reset();
    const cells = this.run.meta.arrays.map_cells, values = this.run.meta.arrays.map_values;
    while (this.applied < this.index.length && this.index[this.applied][0] <= step) {
      const [, guide, start, count] = this.index[this.applied++];
      const grid = this.grids.get(guide);
      for (let k = start; k < start + count; k++) grid[cells[k]] = values[k];
      this.version++;
    }
  }
  image(which) {                                    // ImageData of one guide's map, or all merged
    const [rows, cols] = this.info.shape, img = new ImageData(cols, rows);
    const grids = which === "all" ? [...this.grids.values()] : [this.grids.get(Number(which))];
    for (let iy = 0; iy < rows; iy++) {
      for (let ix = 0; ix < cols; ix++) {
        const cell = iy * cols + ix;
        let v = 0;
        for (const g of grids) if (g && g[cell] > v) v = g[cell];
        const c = MAP_COLOURS[v];
        if (!c) continue;
        const p = ((rows - 1 - iy) * cols + ix) * 4;
        img.data[p] = c[0]; img.data[p + 1] = c[1]; img.data[p + 2] = c[2]; img.data[p + 3] = c[3];
      }
    }
    return img;
  }
}

// ------------------------------------------------------------------ drawing
class View {
  constructor(run) {
    this.run = run;
    this.canvas = document.getElementById("arena");
    this.ctx = this.canvas.getContext("2d");
    this.size = run.header.arena.size_m;
    this.px = this.canvas.width / this.size;
    this.background = this.arenaImage();
    this.mapCanvas = document.createElement("canvas");
    this.mapKey = "";
    this.kinds = [...new Set(run.robots.map((r) => r.kind))];
  }
  toScreen(x, y) { return [x * this.px, this.canvas.height - y * this.px]; }
  toWorld(sx, sy) { return [sx / this.px, (this.canvas.height - sy) / this.px]; }
  arenaImage() {
    const arena = this.run.header.arena, [rows, cols] = arena.shape, bits = this.run.meta.arrays.grid;
    const off = document.createElement("canvas");
    off.width = cols; off.height = rows;
    const octx = off.getContext("2d"), img = octx.createImageData(cols, rows);
    for (let iy = 0; iy < rows; iy++) {
      for (let ix = 0; ix < cols; ix++) {
        const cell = iy * cols + ix, wall = (bits[cell >> 3] >> (7 - (cell & 7))) & 1;
        const p = ((rows - 1 - iy) * cols + ix) * 4, shade = wall ? 70 : 255;
        img.data[p] = img.data[p + 1] = img.data[p + 2] = shade; img.data[p + 3] = 255;
      }
    }
    octx.putImageData(img, 0, 0);
    return off;
  }
  draw(frame, options, selected) {
    const ctx = this.ctx, run = this.run, W = this.canvas.width, H = this.canvas.height;
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(this.background, 0, 0, W, H);
    if (options.map !== "off" && run.maps.info) this.drawMap(frame, options.map);
    this.drawTargets();
    if (options.links) this.drawLinks(frame);
    if (options.trails) this.drawTrails(frame);
    this.drawRobots(frame, options.ids, selected);
  }
  drawMap(frame, which) {
    const maps = this.run.maps;
    maps.advance(this.run.frames[frame]);
    const key = which + ":" + maps.version + ":" + maps.applied;
    if (key !== this.mapKey) {
      const [rows, cols] = maps.info.shape;
      this.mapCanvas.width = cols; this.mapCanvas.height = rows;
      this.mapCanvas.getContext("2d").putImageData(maps.image(which), 0, 0);
      this.mapKey = key;
    }
    const side = maps.info.shape[1] * maps.info.cell_m * this.px;
    this.ctx.drawImage(this.mapCanvas, 0, this.canvas.height - side, side, side);
  }
  drawTargets() {
    const ctx = this.ctx, arena = this.run.header.arena, zone = this.run.header.zone_m || 5;
    for (const [tx, ty] of arena.targets) {
      const [sx, sy] = this.toScreen(tx, ty);
      ctx.fillStyle = "rgba(220, 40, 40, 0.13)";
      ctx.beginPath(); ctx.arc(sx, sy, zone * this.px, 0, 2 * Math.PI); ctx.fill();
      ctx.fillStyle = "#d62728";
      ctx.font = "16px sans-serif"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
      ctx.fillText("\u2605", sx, sy);
    }
    const [hx, hy] = this.toScreen(...arena.home);
    ctx.fillStyle = "#2ca02c";
    ctx.fillRect(hx - 5, hy - 5, 10, 10);
  }
  // The hot loops read the pose array directly: no small arrays made per robot and frame
  // (on a 3-hour run of 128 robots, their garbage caused pauses of 200 ms).
  sx(frame, i) { return this.run.poses[(frame * this.run.n + i) * 3] / this.run.scale[0] * this.px; }
  sy(frame, i) { return this.canvas.height - this.run.poses[(frame * this.run.n + i) * 3 + 1] / this.run.scale[1] * this.px; }
  drawLinks(frame) {
    const ctx = this.ctx, run = this.run;
    ctx.strokeStyle = "rgba(120, 60, 160, 0.35)";
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (const code of run.links(frame)) {
      const a = code >>> 16, b = code & 0xffff;
      if (a >= run.n || b >= run.n) continue;
      ctx.moveTo(this.sx(frame, a), this.sy(frame, a)); ctx.lineTo(this.sx(frame, b), this.sy(frame, b));
    }
    ctx.stroke();
  }
  drawTrails(frame) {
    const ctx = this.ctx, run = this.run;
    const span = Math.max(2, Math.round(TRAIL_SECONDS * run.hz / run.meta.every));
    const first = Math.max(0, frame - span), groups = 6;
    ctx.lineWidth = 1.2;
    for (let g = 0; g < groups; g++) {              // older segments fainter
      const from = first + Math.floor((frame - first) * g / groups);
      const to = first + Math.floor((frame - first) * (g + 1) / groups);
      if (to <= from) continue;
      ctx.globalAlpha = 0.08 + 0.6 * (g + 1) / groups;
      for (const kind of this.kinds) {             // one path per kind and age group
        ctx.strokeStyle = KIND_COLOURS[kind] || "#444";
        ctx.beginPath();
        for (let i = 0; i < run.n; i++) {
          if (run.robots[i].kind !== kind) continue;
          ctx.moveTo(this.sx(from, i), this.sy(from, i));
          for (let f = from + 1; f <= to; f++) ctx.lineTo(this.sx(f, i), this.sy(f, i));
        }
        ctx.stroke();
      }
    }
    ctx.globalAlpha = 1;
  }
  drawRobots(frame, ids, selected) {
    const ctx = this.ctx, run = this.run, r = Math.max(4, (run.header.robot_radius_m || 0.07) * this.px);
    ctx.font = "10px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "bottom";
    for (let i = 0; i < run.n; i++) {
      const sx = this.sx(frame, i), sy = this.sy(frame, i);
      const yaw = run.poses[(frame * run.n + i) * 3 + 2] / run.scale[2];
      const led = run.led(frame, i), lit = led && (led[2] || led[3] || led[4]);
      const kind = KIND_COLOURS[run.robots[i].kind] || "#444";
      ctx.fillStyle = lit ? `rgb(${led[2]}, ${led[3]}, ${led[4]})` : kind;   // the LEDs, the kind as a ring
      ctx.strokeStyle = i === selected ? "#000" : kind;
      ctx.lineWidth = i === selected ? 3 : 2;
      ctx.beginPath(); ctx.arc(sx, sy, i === selected ? r + 2 : r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      ctx.lineWidth = 1.5; ctx.strokeStyle = "#000";
      ctx.beginPath(); ctx.moveTo(sx, sy); ctx.lineTo(sx + 1.8 * r * Math.cos(yaw), sy - 1.8 * r * Math.sin(yaw)); ctx.stroke();
      if (ids) { ctx.fillStyle = "#000"; ctx.fillText(String(run.robots[i].id), sx + r + 1, sy - r + 2); }
    }
  }
  robotAt(sx, sy, frame) {                           // the robot under a click, if any
    let best = -1, bestD = 12;
    for (let i = 0; i < this.run.n; i++) {
      const [px, py] = this.toScreen(...this.run.pose(frame, i)), d = Math.hypot(px - sx, py - sy);
      if (d < bestD) { best = i; bestD = d; }
    }
    return best;
  }
}

// The phases (robots per value of the mission global) and the run's events along the run.
class Timeline {
  constructor(run) {
    this.run = run;
    this.canvas = document.getElementById("timeline");
    this.ctx = this.canvas.getContext("2d");
    this.background = this.render();
  }
  xOf(step) { return (step / Math.max(this.run.meta.steps, 1)) * this.canvas.width; }
  render() {
    const off = document.createElement("canvas"), run = this.run, meta = run.meta;
    off.width = this.canvas.width; off.height = this.canvas.height;
    const ctx = off.getContext("2d"), H = off.height - 14, phases = meta.phases;
    if (phases) {
      for (let k = 0; k < phases.steps.length; k++) {
        const x0 = this.xOf(k ? phases.steps[k - 1] : 0), x1 = this.xOf(phases.steps[k]);
        let y = H;
        phases.counts[k].forEach((count, label) => {
          const h = (count / run.n) * H;
          ctx.fillStyle = PHASE_COLOURS[label % PHASE_COLOURS.length];
          ctx.fillRect(x0, y - h, Math.max(1, x1 - x0), h);
          y -= h;
        });
      }
      ctx.font = "10px sans-serif"; ctx.textBaseline = "top";
      let x = 4;
      phases.labels.forEach((label, k) => {
        ctx.fillStyle = PHASE_COLOURS[k % PHASE_COLOURS.length]; ctx.fillRect(x, H + 3, 9, 9);
        ctx.fillStyle = "#333"; ctx.fillText(label, x + 12, H + 2);
        x += 18 + ctx.measureText(label).width;
      });
    }
    const mark = (seconds, colour, text) => {
      const x = this.xOf(seconds * run.hz);
      ctx.strokeStyle = colour; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, H); ctx.stroke();
      ctx.fillStyle = colour; ctx.font = "10px sans-serif"; ctx.textBaseline = "top"; ctx.textAlign = "left";
      ctx.fillText(text, Math.min(x + 2, off.width - 90), 2);
    };
    const m = meta.metrics || {};
    if (m.first_detection_s != null) mark(m.first_detection_s, "#d62728", "target found");
    for (const [, t] of Object.entries(m.target_done_s || {})) mark(t, "#2ca02c", "target done");
    for (const fault of meta.faults || []) mark(fault.at_s ?? fault.time_s ?? 0, "#7f7f7f", `${fault.kind} ${fault.robot}`);
    return off;
  }
  draw(frame) {
    const ctx = this.ctx;
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.drawImage(this.background, 0, 0);
    const x = this.xOf(this.run.frames[frame]);
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, this.canvas.height); ctx.stroke();
  }
}

// ------------------------------------------------------------------ the side panel
function escapeHtml(v) {
  return String(v).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
}
function show(v) {
  if (v === null || v === undefined) return "nil";
  return typeof v === "number" && !Number.isInteger(v) ? v.toFixed(3) : String(v);
}

function panelHtml(run, i, frame) {
  const step = run.frames[frame], t = (s) => (s / run.hz).toFixed(1) + " s";
  const [x, y, yaw] = run.pose(frame, i), robot = run.robots[i];
  const led = (run.led(frame, i) || [0, 0, 0, 0, 0]).slice(2, 5);
  const rows = (items) => items.length ? `<table>${items.join("")}</table>` : `<p class="none">none</p>`;
  let html = `<h2 id="robot-title">robot ${robot.id} (${robot.kind})</h2>
    <p id="robot-pose">x = ${x.toFixed(2)} m, y = ${y.toFixed(2)} m, heading ${(yaw * 180 / Math.PI).toFixed(0)}&deg;,
    LEDs <span class="swatch" style="background: rgb(${led.join(",")})"></span> ${led.join(", ")}</p>`;
  html += "<h3>watched variables</h3>" + rows(run.watched(i, step).map((w) =>
    `<tr class="watched"><td class="name">${escapeHtml(w.name)}</td><td class="value">${escapeHtml(show(w.value))}</td>
     <td class="when">${w.since === null ? "" : "since " + t(w.since)}</td></tr>`));
  html += "<h3>recent changes</h3>" + rows(run.recent(run.values[i], step, 8).map(([s, , key, v]) =>
    `<tr><td class="when">${t(s)}</td><td class="name">${escapeHtml(run.header.watched[key])}</td><td>${escapeHtml(show(v))}</td></tr>`));
  html += "<h3>stigmergy entries</h3>" + rows(run.stigmergy(i, step).map(([s, , sid, key, v, stamp, writer]) =>
    `<tr><td class="name">${sid}.${escapeHtml(key)}</td><td>${escapeHtml(show(v))}</td>
     <td class="when">ts ${stamp}, robot ${writer}, ${t(s)}</td></tr>`));
  // a robot's sent list is recorded when it changes: each one held until the next (newest first)
  const sent = run.recent(run.sent[i], step, 4);
  const sampled = run.meta.sent_every_s;             // a long run keeps the lists every few seconds
  const held = (k) => {
    const from = sent[k][0], until = k ? sent[k - 1][0] - 1 : step;
    if (sampled) return `at ${t(from)} (sampled every ${sampled.toFixed(1)} s)`;
    return until > from ? `each step from ${t(from)} to ${t(until)}` : `at ${t(from)}`;
  };
  html += "<h3>messages sent</h3>" + (sent.length ? sent.map(([, , msgs], k) =>
    `<p class="when">${held(k)}</p>` + rows(msgs.map(([kind, what, v]) =>
      `<tr><td class="name">${kind}</td><td>${escapeHtml(what)}</td><td>${escapeHtml(show(v))}</td></tr>`))).join("")
    : `<p class="none">none</p>`);
  const heard = [];
  for (const code of run.links(frame)) {
    const a = code >>> 16, b = code & 0xffff, other = a === i ? b : (b === i ? a : -1);
    if (other < 0) continue;
    const last = run.recent(run.sent[other], step - 1, 1)[0];
    for (const [kind, what, v] of (last ? last[2] : [])) {
      heard.push(`<tr><td class="name">from ${run.robots[other].id}</td><td>${kind} ${escapeHtml(what)}</td><td>${escapeHtml(show(v))}</td></tr>`);
    }
  }
  html += "<h3>messages heard (neighbours' last packets)</h3>" + rows(heard.slice(0, 40));
  html += "<h3>log lines</h3>" + rows(run.recent(run.logs[i], step, 10).map(([s, , text]) =>
    `<tr><td class="when">${t(s)}</td><td>${escapeHtml(text)}</td></tr>`));
  return html;
}

// ------------------------------------------------------------------ the player
class Player {
  constructor(run) {
    this.run = run;
    this.view = new View(run);
    this.timeline = new Timeline(run);
    this.frame = 0;
    this.playing = false;
    this.selected = -1;
    this.simTime = 0;
    this.el = (id) => document.getElementById(id);
    this.options = { trails: true, links: true, ids: run.n <= 64, map: "off" };
    this.el("show-ids").checked = this.options.ids;
    this.bind();
    this.fillMapChoices();
    this.summary();
    this.render();
  }
  bind() {
    const el = this.el;
    el("scrub").max = String(this.run.frames.length - 1);
    el("play").onclick = () => this.toggle();
    el("back").onclick = () => this.seek(this.frame - 1);
    el("forward").onclick = () => this.seek(this.frame + 1);
    el("scrub").oninput = () => this.seek(Number(el("scrub").value));
    for (const name of ["trails", "links", "ids"]) {
      el("show-" + name).onchange = (e) => { this.options[name] = e.target.checked; this.render(); };
    }
    el("map-layer").onchange = (e) => { this.options.map = e.target.value; this.render(); };
    this.view.canvas.onclick = (e) => {
      const box = this.view.canvas.getBoundingClientRect();
      const sx = (e.clientX - box.left) * this.view.canvas.width / box.width;
      const sy = (e.clientY - box.top) * this.view.canvas.height / box.height;
      this.select(this.view.robotAt(sx, sy, this.frame));
    };
    this.timeline.canvas.onclick = (e) => {
      const box = this.timeline.canvas.getBoundingClientRect();
      const step = (e.clientX - box.left) / box.width * this.run.meta.steps;
      this.seek(this.frameAtStep(step));
    };
    document.addEventListener("keydown", (e) => {
      if (e.target.tagName === "SELECT" || e.target.tagName === "INPUT" && e.target.type !== "range") return;
      if (e.key === " ") { e.preventDefault(); this.toggle(); }
      if (e.key === "ArrowLeft") this.seek(this.frame - 1);
      if (e.key === "ArrowRight") this.seek(this.frame + 1);
    });
  }
  fillMapChoices() {
    const select = this.el("map-layer"), guides = this.run.maps.guides;
    if (!guides.length) { select.disabled = true; return; }
    select.add(new Option("all guides", "all"));
    for (const g of guides) select.add(new Option(`guide ${this.run.robots[g].id}`, String(g)));
  }
  summary() {
    const run = this.run, meta = run.meta, guides = run.robots.filter((r) => r.kind === "guide").length;
    const outcome = meta.outcome ? `${meta.outcome.status} (${meta.outcome.reason})` : "incomplete recording (the run did not finish)";
    const arena = run.header.arena;
    this.el("summary").innerHTML = `<span id="robot-count">${run.n} robots</span> (${guides} guides, ${run.n - guides} workers)
      in ${escapeHtml(arena.name)}, ${arena.size_m} m &middot; <span id="outcome">${escapeHtml(outcome)}</span>
      after ${(meta.steps / run.hz).toFixed(1)} s`;
  }
  frameAtStep(step) {
    let lo = 0, hi = this.run.frames.length - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (this.run.frames[mid] <= step) lo = mid; else hi = mid - 1; }
    return lo;
  }
  seek(frame) {
    this.frame = Math.max(0, Math.min(this.run.frames.length - 1, frame));
    this.simTime = this.run.time(this.frame);
    this.render();
  }
  select(i) { this.selected = i; this.render(); }
  toggle() {
    this.playing = !this.playing;
    this.el("play").textContent = this.playing ? "pause" : "play";
    if (this.playing) {
      if (this.frame >= this.run.frames.length - 1) this.seek(0);
      this.simTime = this.run.time(this.frame);
      this.last = performance.now();
      requestAnimationFrame((t) => this.tick(t));
    }
  }
  tick(now) {
    if (!this.playing) return;
    const speed = Number(this.el("speed").value);
    this.simTime += (now - this.last) / 1000 * speed;
    this.last = now;
    const frame = this.frameAtStep(Math.round(this.simTime * this.run.hz));
    if (frame !== this.frame) { this.frame = frame; this.render(); }
    if (this.frame >= this.run.frames.length - 1) { this.toggle(); return; }
    requestAnimationFrame((t) => this.tick(t));
  }
  render() {
    const run = this.run, frame = this.frame;
    this.view.draw(frame, this.options, this.selected);
    this.timeline.draw(frame);
    this.el("scrub").value = String(frame);
    this.el("clock").textContent = `t = ${run.time(frame).toFixed(1)} s (step ${run.frames[frame]})`;
    document.body.dataset.frame = String(frame);
    if (this.selected >= 0) this.el("panel").innerHTML = panelHtml(run, this.selected, frame);
  }
}

// For tests and the console: the player, and where robot i is drawn on the page.
window.buzzpyViewer = { ready: false };
unpack(document.getElementById("run-data").textContent).then((meta) => {
  const player = new Player(new Run(meta));
  window.buzzpyViewer = {
    ready: true, player,
    robotOnPage(i) {
      const [sx, sy] = player.view.toScreen(...player.run.pose(player.frame, i));
      const box = player.view.canvas.getBoundingClientRect();
      return [box.left + sx * box.width / player.view.canvas.width, box.top + sy * box.height / player.view.canvas.height];
    },
  };
  document.body.dataset.ready = "1";
}).catch((err) => {
  document.getElementById("summary").textContent = "could not read the run: " + err;
  throw err;
});
