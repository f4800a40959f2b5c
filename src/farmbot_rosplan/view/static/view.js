// The live view: draws /api/state's JSON (pushed over the /ws WebSocket) as SVG.
// Plain browser JavaScript, no build step and nothing fetched from elsewhere.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const $ = (id) => document.getElementById(id);

function el(tag, attrs, parent, text) {
  const node = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v !== null && v !== undefined) node.setAttribute(k, v);
  }
  if (text !== undefined) node.textContent = text;
  if (parent) parent.appendChild(node);
  return node;
}

function clear(node) { while (node.firstChild) node.removeChild(node.firstChild); }
// Touch the DOM only when a value changes: the browser then re-renders only what moved,
// which keeps a watching browser cheap on the machine that runs the garden.
function set(node, name, value) {
  const v = String(value);
  if (node.getAttribute(name) !== v) node.setAttribute(name, v);
}
function text(node, value) { if (node.textContent !== value) node.textContent = value; }
const fmt = (v, d) => (typeof v === "number" && isFinite(v) ? v.toFixed(d === undefined ? 1 : d) : "–");

// ------------------------------------------------------------------ moisture colours
// Below the threshold warm (dry), above it cool (wet): the jump marks the threshold.
function mix(a, b, t) {
  const c = a.map((x, i) => Math.round(x + (b[i] - x) * Math.min(1, Math.max(0, t))));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}
function moistureColour(value, threshold) {
  if (typeof value !== "number") return "#b9ad98";
  if (value < threshold) return mix([150, 70, 30], [235, 190, 80], value / Math.max(threshold, 1e-9));
  return mix([140, 205, 230], [25, 80, 165], (value - threshold) / Math.max(100 - threshold, 1e-9));
}

function drawMoistureScale(threshold) {
  const svg = $("moisture-scale");
  clear(svg);
  for (let v = 0; v < 100; v += 2) {
    el("rect", { x: v * 1.8 + 10, y: 2, width: 3.7, height: 10, fill: moistureColour(v + 1, threshold) }, svg);
  }
  const tx = threshold * 1.8 + 10;
  el("line", { x1: tx, y1: 0, x2: tx, y2: 14, stroke: "#000", "stroke-width": 2, id: "threshold-mark" }, svg);
  el("text", { x: tx, y: 24, "font-size": 9, "text-anchor": "middle" }, svg, `${fmt(threshold, 0)} % threshold`);
  el("text", { x: 10, y: 24, "font-size": 9 }, svg, "0");
  el("text", { x: 190, y: 24, "font-size": 9, "text-anchor": "end" }, svg, "100");
}

// ------------------------------------------------------------------ the bed
let bedKey = null;
const bed = {};

// The smallest distance between two positions (a sweep along x), Infinity for fewer than two.
function closest(positions) {
  const ps = positions.slice().sort((a, b) => a.x - b.x);
  let best = Infinity;
  for (let i = 0; i < ps.length; i++) {
    for (let j = i + 1; j < ps.length && ps[j].x - ps[i].x < best; j++) {
      best = Math.min(best, Math.hypot(ps[j].x - ps[i].x, ps[j].y - ps[i].y));
    }
  }
  return best;
}

function drawBedStatic(garden, threshold) {
  const svg = $("bed");
  clear(svg);
  const xs = [0, garden.bed.x], ys = [0, garden.bed.y];
  for (const p of [...garden.positions, ...garden.tools, garden.seed_tray, garden.seed_bin, garden.home]) {
    xs.push(p.x); ys.push(p.y);
  }
  const x0 = Math.min(...xs) - 700, x1 = Math.max(...xs) + 200;
  const y0 = Math.min(...ys) - 200, y1 = Math.max(...ys) + 250;
  svg.setAttribute("viewBox", `${x0} ${y0} ${x1 - x0} ${y1 - y0}`);
  el("rect", { x: 0, y: 0, width: garden.bed.x, height: garden.bed.y, class: "soil", id: "soil" }, svg);
  for (let x = 500; x < garden.bed.x; x += 500) el("line", { x1: x, y1: 0, x2: x, y2: garden.bed.y, class: "gridline" }, svg);
  for (let y = 500; y < garden.bed.y; y += 500) el("line", { x1: 0, y1: y, x2: garden.bed.x, y2: y, class: "gridline" }, svg);
  // The tool bay: its slots, the seed tray and the seed bin.
  const bay = el("g", { id: "toolbay" }, svg);
  const things = [...garden.tools, garden.seed_tray, garden.seed_bin];
  const bx = Math.min(...things.map((t) => t.x)), by0 = Math.min(...things.map((t) => t.y));
  const by1 = Math.max(...things.map((t) => t.y));
  el("rect", { x: bx - 80, y: by0 - 70, width: 160, height: by1 - by0 + 140, class: "bay" }, bay);
  bed.slots = {};
  for (const t of garden.tools) {
    const g = el("g", { class: "slot", "data-tool": t.name, "data-slot": t.slot }, bay);
    el("rect", { x: t.x - 55, y: t.y - 40, width: 110, height: 80 }, g);
    el("text", { x: bx - 100, y: t.y + 18, "text-anchor": "end" }, g, t.display_name);
    bed.slots[t.name] = g;
  }
  for (const [thing, label] of [[garden.seed_tray, "seed tray"], [garden.seed_bin, "seed bin"]]) {
    const g = el("g", { class: "container", "data-name": thing.name }, bay);
    el("rect", { x: thing.x - 40, y: thing.y - 30, width: 80, height: 60, fill: "#7a5a3a", stroke: "#333", "stroke-width": 6 }, g);
    el("text", { x: bx - 100, y: thing.y + 18, "text-anchor": "end", fill: "#555" }, g, label);
  }
  el("circle", { cx: garden.home.x, cy: garden.home.y, r: 30, fill: "#fff", stroke: "#333", "stroke-width": 8, id: "home" }, svg);
  bed.routeBefore = el("polyline", { class: "route-before", id: "route-before", points: "" }, svg);
  bed.route = el("polyline", { class: "route", id: "route", points: "" }, svg);
  // Plant positions, drawn smaller where they stand closer than the drawing's 300 mm (a dense bed
  // of hundreds of plants: else each row's discs cover the row before), and unlabelled when tiny.
  bed.positions = {};
  const plants = el("g", { id: "plants" }, svg);
  const size = Math.min(1, closest(garden.positions) / 300);
  const scale = size < 1 ? ` scale(${size.toFixed(3)})` : "";
  for (const p of garden.positions) {
    const g = el("g", { class: "position", "data-name": p.name, transform: `translate(${p.x},${p.y})${scale}` }, plants);
    const parts = {
      // the tooltip of the whole disc (first, as SVG has it): position, plant, crop, reading, threshold
      title: el("title", {}, g, p.name),
      disc: el("circle", { class: "disc", r: 120, cx: 0, cy: 0, fill: moistureColour(null, threshold), stroke: "#4a3520" }, g),
      ring: el("circle", { class: "needs-water", r: 150, cx: 0, cy: 0, visibility: "hidden" }, g),
      leaf: el("circle", { class: "leaf", r: 60, cx: 0, cy: 0 }, g),
      empty: el("circle", { class: "empty", r: 60, cx: 0, cy: 0 }, g),
      label: el("text", { x: 0, y: -170, visibility: size < 0.5 ? "hidden" : "visible" }, g, p.name.replace(/^position/, "")),
      // the last reading as a number; too small to read in a dense bed, where the tooltip says it
      m: el("text", { class: "m", x: 0, y: 215, visibility: size < 0.5 ? "hidden" : "visible" }, g, ""),
      weeds: el("g", { class: "weeds" }, svg),
    };
    bed.positions[p.name] = parts;
  }
  bed.strayWeeds = el("g", { class: "weeds stray" }, svg);
  // The gantry: its beam across the bed (FarmBot's gantry spans Y) and the tool head.
  bed.gantry = el("g", { id: "gantry", visibility: "hidden" }, svg);
  bed.beam = el("line", { class: "beam", x1: 0, y1: 0, x2: 0, y2: garden.bed.y }, bed.gantry);
  bed.head = el("circle", { class: "head", r: 45, cx: 0, cy: 0 }, bed.gantry);
  bed.toolHalo = el("text", { class: "halo", x: 0, y: 0 }, bed.gantry, "");
  bed.toolText = el("text", { x: 0, y: 0 }, bed.gantry, "");
  $("bed-caption").textContent = `${garden.name}: ${garden.bed.x} × ${garden.bed.y} mm, ${garden.positions.length} positions`;
  drawMoistureScale(threshold);
}

function drawWeeds(group, weeds) {
  const key = JSON.stringify(weeds || []);
  if (group.dataset.key === key) return;
  group.dataset.key = key;
  clear(group);
  for (const w of weeds || []) {
    el("circle", { class: "weed-mark", cx: w.x, cy: w.y, r: 28, "data-weed": w.name }, group);
  }
}

function renderBed(state) {
  const garden = state.garden;
  const key = (state.parts ? `garden ${state.parts.garden}` : JSON.stringify(garden)) + state.moisture_threshold;
  if (key !== bedKey) { drawBedStatic(garden, state.moisture_threshold); bedKey = key; }
  const threshold = state.moisture_threshold;
  let weedCount = 0, ownThresholds = 0;
  for (const p of state.plants || []) {
    if (p.position === null) { drawWeeds(bed.strayWeeds, p.weeds); weedCount += (p.weeds || []).length; continue; }
    const parts = bed.positions[p.position];
    if (!parts) continue;
    // the plant's own threshold (its crop's), else the garden-wide one (a state from before crops)
    const own = typeof p.threshold === "number" ? p.threshold : threshold;
    if (own !== threshold) ownThresholds++;
    const read = typeof p.moisture === "number";
    set(parts.disc, "fill", moistureColour(p.moisture, own));
    set(parts.leaf, "visibility", p.sown ? "visible" : "hidden");
    set(parts.empty, "visibility", p.sown ? "hidden" : "visible");
    const dry = read ? p.moisture < own : p.needs_water === true;
    set(parts.ring, "visibility", p.sown && dry ? "visible" : "hidden");
    const g = parts.disc.parentNode;
    set(g, "class", "position" + (p.sown ? " sown" : ""));
    // The reading's texts only when what they say changed: 1,000 plants re-rendered 5 times a second
    const shown = parts.shown;
    if (!shown || shown.moisture !== p.moisture || shown.own !== own || shown.plant !== p.plant || shown.crop !== p.crop) {
      parts.shown = { moisture: p.moisture, own, plant: p.plant, crop: p.crop };
      text(parts.m, read ? `${fmt(p.moisture, 0)} %` : "");
      set(parts.m, "class", read && dry ? "m dry" : "m");
      text(parts.title, `${p.position}${p.plant ? ` (${p.plant})` : ""}${p.crop ? `, ${p.crop}` : ""}: moisture `
        + `${read ? `${fmt(p.moisture, 1)} %` : "not read yet"}, threshold ${fmt(own, Number.isInteger(own) ? 0 : 1)} %`);
      set(g, "data-plant", p.plant || "");
      set(g, "data-moisture", read ? p.moisture : "");
      set(g, "data-threshold", own);
    }
    drawWeeds(parts.weeds, p.weeds);
    weedCount += (p.weeds || []).length;
  }
  bed.weedCount = weedCount;
  text($("moisture-note"), ownThresholds
    ? `${ownThresholds} plant${ownThresholds === 1 ? "" : "s"} coloured by their crop's own threshold (in each disc's tooltip)` : "");
  // Tools in their slots, from the KB.
  const inSlots = (state.kb && state.kb.tools_in_slots) || {};
  for (const [tool, g] of Object.entries(bed.slots)) set(g, "class", "slot" + (inSlots[tool] ? " full" : ""));
  // The plan's route (and the one before the optimiser, when it ran).
  const pts = (route) => (route || []).map((p) => `${p.x},${p.y}`).join(" ");
  set(bed.route, "points", pts(state.plan && state.plan.route));
  set(bed.routeBefore, "points", pts(state.plan && state.plan.route_before));
  // The gantry, where the device last said it is.
  const d = state.device || {};
  if (typeof d.x === "number" && typeof d.y === "number") {
    set(bed.gantry, "visibility", "visible");
    set(bed.gantry, "data-x", d.x);
    set(bed.gantry, "data-y", d.y);
    set(bed.beam, "x1", d.x); set(bed.beam, "x2", d.x);
    set(bed.head, "cx", d.x); set(bed.head, "cy", d.y);
    const tool = d.tool || (state.kb && state.kb.tool_display) || "no tool";
    for (const t of [bed.toolHalo, bed.toolText]) {
      set(t, "x", d.x + 70); set(t, "y", d.y - 60); text(t, tool);
    }
    text($("gantry-text"), `x ${fmt(d.x, 0)} y ${fmt(d.y, 0)} z ${fmt(d.z, 0)} mm, ${tool}`);
  }
}

// ------------------------------------------------------------------ the program
let programKey = null;
const graph = {};

function drawProgram(program) {
  const svg = $("program-graph");
  clear(svg);
  const W = 420, H = 300, R = 24;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const defs = el("defs", {}, svg);
  for (const [id, colour] of [["arrow", "#667"], ["arrow-current", "#d07a1b"]]) {
    const m = el("marker", { id, viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 7, markerHeight: 7, orient: "auto-start-reverse" }, defs);
    el("path", { d: "M0,0 L10,5 L0,10 z", fill: colour }, m);
  }
  const states = program.states || [];
  const pos = {};
  const cx = W / 2, cy = H / 2, rr = Math.min(W, H) / 2 - 50;
  states.forEach((s, i) => {
    const a = -Math.PI / 2 + (2 * Math.PI * i) / Math.max(states.length, 1);
    pos[s] = states.length === 1 ? [cx, cy] : [cx + rr * Math.cos(a) * 1.25, cy + rr * Math.sin(a)];
  });
  graph.edges = {};
  const seen = {};
  const edges = el("g", {}, svg);
  for (const t of program.transitions || []) {
    const a = pos[t.start], b = pos[t.end];
    if (!a || !b) continue;
    const pair = [t.start, t.end].join("\u0000");
    const k = (seen[pair] = (seen[pair] || 0) + 1);
    const g = el("g", { class: "edge", "data-transition": t.name }, edges);
    let d, lx, ly;
    if (t.start === t.end) {
      const s = 28 + 14 * k;
      d = `M${a[0] - 10},${a[1] - R} C${a[0] - s},${a[1] - R - 2 * s} ${a[0] + s},${a[1] - R - 2 * s} ${a[0] + 10},${a[1] - R}`;
      lx = a[0]; ly = a[1] - R - 1.5 * s - 4;
    } else {
      const dx = b[0] - a[0], dy = b[1] - a[1], len = Math.hypot(dx, dy) || 1;
      const nx = -dy / len, ny = dx / len, bend = 18 + 22 * (k - 1);
      const mx = (a[0] + b[0]) / 2 + nx * bend, my = (a[1] + b[1]) / 2 + ny * bend;
      const u = (p, q) => { const l = Math.hypot(q[0] - p[0], q[1] - p[1]) || 1; return [p[0] + (R * (q[0] - p[0])) / l, p[1] + (R * (q[1] - p[1])) / l]; };
      const s0 = u(a, [mx, my]), s1 = u(b, [mx, my]);
      d = `M${s0[0]},${s0[1]} Q${mx},${my} ${s1[0]},${s1[1]}`;
      lx = (a[0] + b[0]) / 4 + mx / 2; ly = (a[1] + b[1]) / 4 + my / 2;
    }
    el("path", { d, "marker-end": "url(#arrow)" }, g);
    const label = el("text", { x: lx, y: ly, "text-anchor": "middle" }, g, t.name);
    graph.edges[t.name] = { g, label, path: g.firstChild };
  }
  graph.states = {};
  const nodes = el("g", {}, svg);
  for (const s of states) {
    const g = el("g", { class: "state", "data-state": s, transform: `translate(${pos[s][0]},${pos[s][1]})` }, nodes);
    el("circle", { r: R }, g);
    el("text", {}, g, s);
    graph.states[s] = g;
  }
}

function renderProgram(state) {
  const p = state.program || {};
  const program = p.program || { states: [], transitions: [] };
  const key = state.parts ? `program ${state.parts.program}` : JSON.stringify(program);
  if (key !== programKey) { drawProgram(program); programKey = key; }
  for (const [s, g] of Object.entries(graph.states || {})) set(g, "class", "state" + (s === p.state ? " current" : ""));
  const current = p.current && p.running ? p.current.name : null;
  const history = p.history || {};
  for (const [name, e] of Object.entries(graph.edges || {})) {
    const on = name === current;
    set(e.g, "class", "edge" + (on ? " current" : ""));
    set(e.path, "marker-end", on ? "url(#arrow-current)" : "url(#arrow)");
    text(e.label, `${name} ×${history[name] || 0}`);
  }
  text($("program-state"), p.state || "–");
  text($("current-transition"), p.current ? `${p.current.name} (${p.current.start} → ${p.current.end})` : "–");
  const list = $("goal-list");
  const goals = (p.current && p.current.goals) || [];
  const goalsKey = goals.join("\n");
  if (list.dataset.text !== goalsKey) {
    list.dataset.text = goalsKey;
    clear(list);
    for (const g of goals) { const li = document.createElement("li"); li.textContent = g; list.appendChild(li); }
  }
}

// ------------------------------------------------------------------ the calendar (docs/calendar.md)
function fillList(list, lines) {
  const key = lines.join("\n");
  if (list.dataset.text === key) return;
  list.dataset.text = key;
  clear(list);
  for (const line of lines) { const li = document.createElement("li"); li.textContent = line; list.appendChild(li); }
}

function renderCalendar(state) {
  const c = (state.program || {}).calendar;
  $("calendar-panel").hidden = !c;
  if (!c) return;
  text($("calendar-caption"), `garden time ${c.now}`);
  text($("calendar-waiting"), c.waiting ? `waiting ${c.waiting}` : "");
  fillList($("calendar-next"), (c.asked || []).map(a => `${a.name}: asked by hand at ${a.asked}`)
    .concat((c.next || []).map(n => `${n.name} at ${n.due}`)));
  fillList($("calendar-last"), (c.last || []).slice().reverse().map(r =>
    `${r.name} (${r.kind})${r.due ? `, due ${r.due}` : ""}, started ${r.started}`)
    .concat((c.dropped || []).map(d => `${d.name}: ${d.reason}`)));
}

// ------------------------------------------------------------------ the plan
let planCount = -1;

function renderPlan(state) {
  const plan = state.plan || { actions: [] };
  const list = $("plan-list");
  if (plan.count !== planCount || list.children.length !== plan.actions.length) {
    clear(list);
    for (const a of plan.actions) {
      const li = document.createElement("li");
      li.textContent = a.text;
      li.dataset.id = a.id;
      list.appendChild(li);
    }
    planCount = plan.count;
  }
  let currentLi = null;
  plan.actions.forEach((a, i) => {
    const li = list.children[i];
    if (!li) return;
    if (li.className !== a.status) li.className = a.status;
    if (a.status === "current") currentLi = li;
  });
  if (currentLi) {
    // Scroll the list itself, not the page, so the current action stays in sight.
    const top = currentLi.offsetTop - list.offsetTop;
    if (top < list.scrollTop || top > list.scrollTop + list.clientHeight - 20) list.scrollTop = Math.max(0, top - 60);
  }
  text($("current-action"), plan.current ? plan.current.text : "–");
  $("plan-caption").textContent = plan.actions.length
    ? `${plan.done} of ${plan.actions.length} done${plan.route_before ? ", route before the optimiser dashed" : ""}` : "";
  const r = plan.route_optimiser;
  $("route-caption").textContent = r
    ? (r.changed ? `route optimiser: move cost ${fmt(r.cost_before, 0)} → ${fmt(r.cost_after, 0)}`
      : `route optimiser: the planner's route kept (move cost ${fmt(r.cost_after, 0)})`) : "";
}

// ------------------------------------------------------------------ the figures
const ROWS = [
  ["Total time", "total_sim", "total_wall"],
  ["Dispatching and execution", "dispatch_exec_sim", "dispatch_exec_wall"],
  ["  move actions", "move_sim", "move_wall"],
  ["  rest", "rest_sim", null],
  ["Planner (limit)", "planner_limit", "planner_limit"],
  ["Planner (actual)", "planner_time", "planner_time"],
  ["  to the last plan", "planner_last_plan", "planner_last_plan"],
  ["Other (APP, ROS)", "other_wall", "other_wall"],
];

function drawBars(svg, values, failed, scale, unit) {
  clear(svg);
  const n = Math.max(values.length, 1), W = Math.max(300, n * 14), H = 90, top = 12, bottom = 14;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const max = Math.max(1e-9, ...values.map((v) => (typeof v === "number" ? v * scale : 0)));
  const bw = (W - 30) / n;
  el("line", { x1: 28, y1: H - bottom, x2: W, y2: H - bottom }, svg);
  el("text", { x: 0, y: top }, svg, `${fmt(max, max < 10 ? 1 : 0)}${unit}`);
  values.forEach((v, i) => {
    const h = typeof v === "number" ? ((v * scale) / max) * (H - top - bottom) : 0;
    el("rect", { x: 30 + i * bw + 1, y: H - bottom - h, width: Math.max(1, bw - 2), height: h, class: failed[i] ? "failed" : "" }, svg);
    if (n <= 40 || i % 5 === 0) el("text", { x: 30 + i * bw + bw / 2, y: H - 2, "text-anchor": "middle" }, svg, String(i + 1));
  });
}

function renderFigures(state) {
  const f = state.figures || {};
  const b = f.breakdown || null;
  const body = document.querySelector("#breakdown tbody");
  clear(body);
  for (const [label, sim, wall] of ROWS) {
    const tr = document.createElement("tr");
    const wallValue = wall ? b && b[wall] : b && b.dispatch_exec_wall - b.move_wall;
    for (const v of [label, b ? fmt(b[sim], 2) : "–", b ? fmt(wallValue, 2) : "–"]) {
      const td = document.createElement("td"); td.textContent = v; tr.appendChild(td);
    }
    body.appendChild(tr);
  }
  const t = f.transitions || [];
  const failed = t.map((r) => r.succeeded === false);
  drawBars($("bars-move"), t.map((r) => r.move), failed, 1, " s");
  drawBars($("bars-other"), t.map((r) => r.other), failed, 1000, " ms");
}

// ------------------------------------------------------------------ the whole page
let lastFigures = null;

function render(state) {
  renderBed(state);
  renderProgram(state);
  renderCalendar(state);
  renderPlan(state);
  const figuresKey = JSON.stringify(state.figures);
  if (figuresKey !== lastFigures) { renderFigures(state); lastFigures = figuresKey; }
  const d = state.device || {};
  const ago = typeof d.updated === "number" ? `${fmt(state.time - d.updated, 1)} s ago` : "never";
  const kb = state.kb || {};
  $("footer").textContent = `state v${state.version} · device status ${ago}${d.clock !== null && d.clock !== undefined ? `, device clock ${fmt(d.clock, 1)} s` : ""}`
    + ` · KB ${kb.fact_count || 0} facts${kb.error ? ` (KB: ${kb.error})` : ""}`
    + ` · ${bed.weedCount || 0} weeds standing${state.errors && state.errors.count ? ` · ${state.errors.count} bad inputs skipped` : ""}`;
  document.body.dataset.version = state.version;
}

// The large parts that change seldom (the garden's layout, the program's definition, the plan's
// action texts) come only in a whole state; a "lite" state has the rest and says by `parts` which
// of them it goes with (view/server.py _lite), and the plan's statuses as runs.
const kept = { parts: null, garden: null, program: null, actions: [] };

function withParts(state) {
  if (!state.lite) {
    kept.parts = state.parts || null;
    kept.garden = state.garden;
    kept.program = state.program ? state.program.program : null;
    kept.actions = (state.plan && state.plan.actions) || [];
    return state;
  }
  state.garden = kept.garden;
  if (state.program) state.program.program = kept.program;
  const actions = [];
  let i = 0;
  for (const [status, n] of (state.plan && state.plan.statuses) || []) {
    for (let k = 0; k < n && i < kept.actions.length; k++, i++) actions.push(Object.assign({}, kept.actions[i], { status }));
  }
  if (state.plan) state.plan.actions = actions;
  return state;
}

let retry = 500;

function connect() {
  const badge = $("connection");
  const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  ws.onopen = () => { badge.textContent = "live"; badge.className = "badge on"; retry = 500; };
  ws.onmessage = (event) => {
    let state;
    try { state = JSON.parse(event.data); } catch (err) { console.warn("farm view: bad state message", err); return; }
    render(withParts(state));
  };
  ws.onclose = () => {
    badge.textContent = "reconnecting…"; badge.className = "badge off";
    setTimeout(connect, retry);
    retry = Math.min(5000, retry * 2);
  };
}

connect();
