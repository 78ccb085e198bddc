// The console: wires the map views, the forms and the service together; the state lives in the URL.
import { api } from "./api.js";
import { buildForm, readForm } from "./form.js";
import { drawGantt } from "./gantt.js";
import { MapView } from "./mapview.js";

const $ = (id) => document.getElementById(id);
const body = document.body;
const state = { map: null, meta: null, start: null, goal: null, stops: [], planners: {}, seq: 0 };
const views = [new MapView($("canvas-a"), { onCell }), new MapView($("canvas-b"), { onCell })];

function status(text, error = false) {
  $("status").textContent = text;
  $("status").className = error ? "error" : "";
}

const cellParam = (text) => (text ? text.split(",").map(Number) : null);

// ------------------------------------------------------------------ URL <-> state
function readUrl() {
  const q = new URLSearchParams(location.search);
  const params = {};
  for (const [k, v] of q) if (k.startsWith("p.")) params[k.slice(2)] = v === "none" ? null : isNaN(Number(v)) ? v : Number(v);
  if (q.get("map")) $("map-id").value = q.get("map");
  if (q.get("planner") && state.planners[q.get("planner")]) $("planner").value = q.get("planner");
  if (q.get("compare") && state.planners[q.get("compare")]) {
    $("compare").checked = true;
    $("planner-b").value = q.get("compare");
  }
  if (q.get("explored") === "0") $("show-explored").checked = false;
  if (q.get("trajectory") === "1") $("show-trajectory").checked = true;
  if (q.get("turn")) $("turn-radius").value = q.get("turn");
  if (q.get("heading")) $("start-heading").value = q.get("heading");
  return { start: cellParam(q.get("start")), goal: cellParam(q.get("goal")), params };
}

function writeUrl() {
  const q = new URLSearchParams();
  const keep = new URLSearchParams(location.search).get("token");
  q.set("map", state.map);
  if (state.start) q.set("start", state.start.join(","));
  if (state.goal) q.set("goal", state.goal.join(","));
  q.set("planner", $("planner").value);
  if ($("compare").checked) q.set("compare", $("planner-b").value);
  if (!$("show-explored").checked) q.set("explored", "0");
  if ($("show-trajectory").checked) q.set("trajectory", "1");
  if (Number($("turn-radius").value) > 0) q.set("turn", $("turn-radius").value);
  if ($("start-heading").value.trim()) q.set("heading", $("start-heading").value.trim());
  for (const [k, v] of Object.entries(currentParams())) q.set(`p.${k}`, v === null ? "none" : String(v));
  if (keep) q.set("token", keep);
  history.replaceState(null, "", `?${q}`);
}

// ------------------------------------------------------------------ map
async function loadMap(id) {
  body.dataset.ready = "false";
  status(`loading ${id} ...`);
  const [meta, grid] = await Promise.all([api(`/api/maps/${encodeURIComponent(id)}`), api(`/api/maps/${encodeURIComponent(id)}/grid`)]);
  Object.assign(state, { map: id, meta, stops: [] });
  for (const v of views) {
    v.overlay = { showExplored: $("show-explored").checked };
    v.setMap(meta, grid);
  }
  status(`${id}: ${meta.width} x ${meta.height} cells at ${meta.resolution_m} m`);
  body.dataset.ready = "true";
}

// ------------------------------------------------------------------ planning
const currentParams = () => readForm($("params"), state.planners[$("planner").value]);

function setMarks() {
  for (const v of views) Object.assign(v.overlay, { start: state.start, goal: state.goal, stops: state.stops });
  $("stops-list").textContent = state.stops.length ? state.stops.map((s) => `(${s})`).join(" ") : "no stops";
}

// with "trajectory" ticked, the plan shown is the one the trajectory was built on (planned on the
// map inflated for the robot), so path, explored cells, metrics and travel time belong together
// the robot of the form: a turn radius > 0 (a robot that cannot pivot) and a start heading; the
// service checks both and answers 422 naming the field
function robotFields() {
  const radius = $("turn-radius").value.trim();
  const heading = $("start-heading").value.trim();
  const extra = {};
  if (radius && Number(radius) !== 0) extra.robot = { min_turn_radius_m: Number(radius) };
  if (heading) extra.start_heading_rad = Number(heading);
  return extra;
}

async function planOne(view, planner, params) {
  const query = { map: state.map, start: state.start, goal: state.goal, planner, params, explored: true };
  let rec, traj = null;
  if ($("show-trajectory").checked) {
    const res = await api("/api/trajectory", { ...query, ...robotFields() });
    rec = res.plan;
    traj = res.trajectory.status === "success" ? res.trajectory : null;
  } else {
    rec = await api("/api/plan", query);
  }
  Object.assign(view.overlay, { path: rec.path, trajectory: traj, robot: null, driven: null });
  view.setExplored(rec.explored);
  view.draw();
  return { rec, traj };
}

async function plan() {
  if (!state.start || !state.goal) return status("place a start (left click) and a goal (right click)");
  setMarks();
  writeUrl();
  status("planning ...");
  const seq = ++state.seq;
  try {
    const runs = [planOne(views[0], $("planner").value, currentParams())];
    if ($("compare").checked) runs.push(planOne(views[1], $("planner-b").value, {}));
    const results = await Promise.all(runs);
    if (seq !== state.seq) return; // a newer plan is on its way
    showMetrics(results);
    const a = results[0].rec;
    body.dataset.planStatus = a.status;
    body.dataset.planLengthM = a.length_m === null ? "" : String(a.length_m);
    if (results[0].traj) body.dataset.trajectoryTravelTimeS = String(results[0].traj.travel_time_s);
    else delete body.dataset.trajectoryTravelTimeS;
    body.dataset.planSeq = String(seq);
    status(`${a.planner}: ${a.status} (${a.reason})`);
  } catch (err) {
    body.dataset.planStatus = "error";
    body.dataset.planSeq = String(seq);
    status(err.message, true);
  }
}

function showMetrics(results) {
  const fmt = (v, d = 2) => (v === null || v === undefined ? "-" : typeof v === "number" ? v.toFixed(d) : v);
  const rows = [
    ["planner", (r) => r.rec.planner],
    ["status", (r) => r.rec.status],
    ["length m", (r) => fmt(r.rec.length_m)],
    ["turns", (r) => fmt(r.rec.metrics && r.rec.metrics.turns, 0)],
    ["travel time s", (r) => fmt(r.traj ? r.traj.travel_time_s : r.rec.metrics && r.rec.metrics.travel_time_s, 1)],
    ["planning ms", (r) => fmt(1000 * r.rec.time_s, 1)],
    ["expanded", (r) => fmt(r.rec.expanded, 0)],
  ];
  $("metrics").replaceChildren(
    ...rows.map(([name, get]) => {
      const tr = document.createElement("tr");
      tr.insertCell().textContent = name;
      for (const r of results) tr.insertCell().textContent = get(r);
      return tr;
    }),
  );
  $("caption-a").textContent = `${results[0].rec.planner}: ${fmt(results[0].rec.length_m)} m`;
  if (results[1]) $("caption-b").textContent = `${results[1].rec.planner}: ${fmt(results[1].rec.length_m)} m`;
}

function onCell(cell, what) {
  if (what === "stop") state.stops.push(cell);
  else state[what] = cell;
  setMarks();
  for (const v of views) v.draw();
  if (what !== "stop" && state.start && state.goal) plan();
}

// ------------------------------------------------------------------ mission
async function mission() {
  if (!state.start || !state.goal) return status("place a start and a goal first", true);
  const stops = [state.start, ...state.stops, state.goal];
  status("planning the mission ...");
  try {
    const res = await api("/api/mission", {
      map: state.map, stops, planner: $("planner").value, params: currentParams(),
      optimize_order: $("optimize-order").checked, service_time_s: Number($("service-time").value) || 0,
    });
    Object.assign(views[0].overlay, { path: res.route.path, trajectory: null });
    views[0].setExplored(null);
    views[0].draw();
    drawGantt($("gantt"), res.schedule, res.makespan_s);
    body.dataset.missionStatus = res.route.status;
    status(`mission: ${res.route.status}, ${res.route.length_m === null ? "-" : res.route.length_m.toFixed(1)} m, ${res.makespan_s === null ? "-" : res.makespan_s.toFixed(0)} s`);
  } catch (err) {
    status(err.message, true);
  }
}

// ------------------------------------------------------------------ simulation
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function simulate() {
  if (!state.start || !state.goal) return status("place a start and a goal first", true);
  const bar = $("sim-progress");
  const say = (text, error = false) => {
    $("sim-status").textContent = text;
    $("sim-status").className = error ? "error" : "";
  };
  body.dataset.simState = "running";
  try {
    let job = await api("/api/simulate", {
      map: state.map, start: state.start, goal: state.goal, planner: $("planner").value,
      temporary: Number($("sim-temporary").value) || 0, seed: Number($("sim-seed").value) || 0,
      ...robotFields(),
    });
    while (job.state === "queued" || job.state === "running") {
      if (job.progress === null || job.progress === 0) bar.removeAttribute("value"); // indeterminate
      else bar.value = job.progress;
      say(`simulating ... ${job.elapsed_s.toFixed(1)} s`);
      await sleep(300);
      job = await api(`/api/jobs/${job.id}`);
    }
    if (job.state !== "done") throw new Error(job.error || "simulation failed");
    await playBack(job.result, bar, say);
  } catch (err) {
    body.dataset.simState = "failed";
    say(err.message, true);
  }
}

function playBack(result, bar, say) {
  const sim = result.simulation, run = sim.trajectory, v = views[0];
  const xy = run.x.map((x, i) => [x, run.y[i]]);
  const tEnd = run.t[run.t.length - 1] || 0;
  const speedup = Math.max(10, tEnd / 5); // the whole run in at most about 5 s
  v.setTemporary(result.temporary_mask);
  v.setExplored(null);
  Object.assign(v.overlay, { driven: xy, robotRadiusCells: sim.robot_radius_m / state.meta.resolution_m });
  body.dataset.simState = "playing";
  body.dataset.simStatus = sim.status;
  body.dataset.simCusps = String(sim.cusps);
  body.dataset.simReverseS = String(sim.reverse_time_s);
  const backing = sim.cusps > 0 ? `, ${sim.reverse_time_s.toFixed(1)} s reversing` : "";
  return new Promise((resolve) => {
    const t0 = performance.now();
    const frame = (now) => {
      const t = Math.min(tEnd, ((now - t0) / 1000) * speedup);
      let k = 0;
      while (k < run.t.length - 1 && run.t[k + 1] <= t) k++;
      Object.assign(v.overlay, { drivenUpTo: k + 1, robot: xy[k] });
      v.draw();
      bar.value = tEnd > 0 ? t / tEnd : 1;
      body.dataset.simProgress = bar.value.toFixed(3);
      say(`${sim.status}: t = ${t.toFixed(1)} of ${tEnd.toFixed(1)} s, ${sim.replans} replans${backing}`);
      if (t < tEnd) requestAnimationFrame(frame);
      else {
        body.dataset.simState = "played";
        resolve();
      }
    };
    requestAnimationFrame(frame);
  });
}

// ------------------------------------------------------------------ start
async function main() {
  const { planners } = await api("/api/planners");
  for (const p of planners) {
    state.planners[p.name] = p;
    $("planner").add(new Option(p.name, p.name));
    $("planner-b").add(new Option(p.name, p.name));
  }
  $("planner").value = "astar";
  $("planner-b").value = "dijkstra" in state.planners ? "dijkstra" : planners[0].name;
  const url = readUrl();
  buildForm($("params"), state.planners[$("planner").value], url.params);
  $("view-b").hidden = !$("compare").checked;
  api("/api/maps").then(({ maps }) => $("map-ids").replaceChildren(...maps.map((m) => new Option(m.id))));

  $("planner").addEventListener("change", () => {
    buildForm($("params"), state.planners[$("planner").value]);
    plan();
  });
  $("params").addEventListener("change", plan);
  $("params").addEventListener("submit", (e) => e.preventDefault());
  $("compare").addEventListener("change", () => {
    $("view-b").hidden = !$("compare").checked;
    plan();
  });
  $("planner-b").addEventListener("change", plan);
  $("show-explored").addEventListener("change", () => {
    for (const v of views) (v.overlay.showExplored = $("show-explored").checked), v.draw();
    writeUrl();
  });
  $("show-trajectory").addEventListener("change", plan);
  $("plan").addEventListener("click", plan);
  $("mission").addEventListener("click", mission);
  $("clear-stops").addEventListener("click", () => ((state.stops = []), setMarks(), views[0].draw()));
  $("simulate").addEventListener("click", simulate);
  $("load-map").addEventListener("click", async () => {
    try {
      await loadMap($("map-id").value.trim());
      state.start = state.meta.default_start;
      state.goal = state.meta.default_goal;
      plan();
    } catch (err) {
      status(err.message, true);
    }
  });

  await loadMap($("map-id").value.trim());
  state.start = url.start || state.meta.default_start;
  state.goal = url.goal || state.meta.default_goal;
  setMarks();
  for (const v of views) v.draw();
  if (url.start && url.goal) await plan();
}

// for tests and automation: where a cell is on the main canvas
window.petropath = { cellToCanvas: (cell) => views[0].cellToCanvas(cell), state };

main().catch((err) => status(err.message, true));
