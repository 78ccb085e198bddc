// The console: wires the map views, the forms and the service together; the state lives in the URL.
import { api, mapUrl } from "./api.js";
import { buildForm, number, numberOrDefault, readForm } from "./form.js";
import { drawGantt, ganttText } from "./gantt.js";
import { MapView } from "./mapview.js";
import { showMetrics } from "./metrics.js";
import { getToken, setToken, takeTokenFromUrl } from "./token.js";
import { cellParam, readUrl, writeUrl } from "./url.js";

const $ = (id) => document.getElementById(id);
const body = document.body;
// seq numbers every plan and mission drawing, simSeq every simulation, mapSeq every map load: an
// answer whose number is no longer the latest (a newer click, another map) is dropped, never
// drawn over the new one
const state = {
  map: null, meta: null, start: null, goal: null, stops: [], planners: {}, formPlanner: null,
  seq: 0, simSeq: 0, mapSeq: 0,
};
const views = [new MapView($("canvas-a"), { onCell }), new MapView($("canvas-b"), { onCell })];

function status(text, error = false) {
  $("status").textContent = text;
  $("status").className = error ? "error" : "";
}

// ------------------------------------------------------------------ map
// a new plan or map ends the simulation of the old one: its job's answers and its playback are
// dropped, and the robot, its track and the temporary obstacles leave the canvas
function stopSimulation() {
  state.simSeq++;
  $("simulate").disabled = false;
  if (["running", "playing"].includes(body.dataset.simState)) body.dataset.simState = "cancelled";
  $("sim-status").textContent = "";
  $("sim-progress").value = 0;
  Object.assign(views[0].overlay, { robot: null, driven: null, temporary: null });
  views[0].draw();
}

// load a map; true once it is drawn, false when a later load was asked for meanwhile (the last
// Load clicked wins: an older, slower answer is dropped like a stale plan)
async function loadMap(id) {
  const mapSeq = ++state.mapSeq;
  const current = () => mapSeq === state.mapSeq;
  body.dataset.ready = "false";
  status(`loading ${id} ...`);
  let meta, grid;
  try {
    [meta, grid] = await Promise.all([api(mapUrl(id)), api(mapUrl(id, "/grid"))]);
  } catch (err) {
    if (!current()) return false;
    if (state.map) {
      body.dataset.ready = "true"; // the map before is still there, and usable
      $("map-id").value = state.map; // and the box says so
    }
    throw err;
  }
  if (!current()) return false;
  // plans, missions and simulations of the map before are dropped when they answer
  state.seq++;
  stopSimulation();
  drawGantt($("gantt"), null, 0);
  $("gantt-text").textContent = ganttText(null, 0);
  $("metrics").replaceChildren();
  Object.assign(state, { map: id, meta, stops: [] });
  for (const v of views) {
    v.overlay = { showExplored: $("show-explored").checked };
    v.setMap(meta, grid);
  }
  status(`${id}: ${meta.width} x ${meta.height} cells at ${meta.resolution_m} m`);
  body.dataset.ready = "true";
  return true;
}

// ------------------------------------------------------------------ planning
const currentParams = () => readForm($("params"), state.planners[$("planner").value]);

function setMarks() {
  for (const v of views) Object.assign(v.overlay, { start: state.start, goal: state.goal, stops: state.stops });
  for (const what of ["start", "goal"]) $(`${what}-cell`).value = state[what] ? state[what].join(",") : "";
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
  // not a number: sent as typed, so the service answers 422 naming the field (NaN went as null)
  if (radius && Number(radius) !== 0) extra.robot = { min_turn_radius_m: number(radius) };
  if (heading) extra.start_heading_rad = number(heading);
  return extra;
}

// one planner's answer: {rec: the plan, traj: the trajectory when it succeeded, trajFailed: the
// trajectory when it did not}; nothing is drawn here (see plan)
async function planOne(planner, params) {
  const query = { map: state.map, start: state.start, goal: state.goal, planner, params, explored: $("show-explored").checked };
  if (!$("show-trajectory").checked) return { rec: await api("/api/plan", query), traj: null, trajFailed: null };
  const res = await api("/api/trajectory", { ...query, ...robotFields() });
  const t = res.trajectory;
  if (!res.plan) throw new Error(`trajectory: ${t.status} (${t.reason})`); // refused before planning
  return { rec: res.plan, traj: t.status === "success" ? t : null, trajFailed: t.status === "success" ? null : t };
}

// draw one view's answer, or clear it (null); a new plan also clears a played-back simulation
function show(view, result) {
  Object.assign(view.overlay, {
    path: result ? result.rec.path : null, trajectory: result ? result.traj : null, robot: null, driven: null, temporary: null,
  });
  view.setExplored(result ? result.rec.explored : null);
  view.draw();
}

async function plan() {
  if (!state.start || !state.goal) return status("place a start (left click) and a goal (right click)");
  setMarks();
  writeUrl(state, currentParams());
  status("planning ...");
  const seq = ++state.seq;
  stopSimulation(); // the playback belonged to the plan before
  const names = [$("planner").value, ...($("compare").checked ? [$("planner-b").value] : [])];
  const settled = await Promise.allSettled(names.map((name, i) => planOne(name, i === 0 ? currentParams() : {})));
  if (seq !== state.seq) return; // a newer plan (or another map) is on its way: draw nothing of this one
  const results = settled.map((r) => (r.status === "fulfilled" ? r.value : null));
  results.forEach((r, i) => show(views[i], r));
  $("sim-status").textContent = "";
  showMetrics($("metrics"), [$("caption-a"), $("caption-b")], results, names, $("show-trajectory").checked);
  body.dataset.planSeq = String(seq);
  const errors = settled.map((r, i) => (r.status === "rejected" ? `${names[i]}: ${r.reason.message}` : null));
  if (!results[0]) {
    body.dataset.planStatus = "error";
    for (const key of ["planLengthM", "trajectoryTravelTimeS", "trajectoryLengthM", "trajectoryStatus"]) delete body.dataset[key];
    return status(settled[0].reason.message, true);
  }
  const { rec: a, traj, trajFailed } = results[0];
  body.dataset.planStatus = a.status;
  body.dataset.planLengthM = a.length_m === null ? "" : String(a.length_m);
  if (traj) Object.assign(body.dataset, { trajectoryTravelTimeS: traj.travel_time_s, trajectoryLengthM: traj.length_m });
  else for (const key of ["trajectoryTravelTimeS", "trajectoryLengthM"]) delete body.dataset[key];
  if (trajFailed) body.dataset.trajectoryStatus = trajFailed.status;
  else delete body.dataset.trajectoryStatus;
  const drive = trajFailed ? `; the robot cannot drive it: trajectory ${trajFailed.status} (${trajFailed.reason})` : "";
  const other = errors[1] ? `; ${errors[1]}` : "";
  status(`${a.planner}: ${a.status} (${a.reason})${drive}${other}`, Boolean(trajFailed || errors[1]));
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
  const seq = ++state.seq;
  stopSimulation();
  try {
    const service = $("service-time").value.trim();
    const res = await api("/api/mission", {
      map: state.map, stops, planner: $("planner").value, params: currentParams(),
      optimize_order: $("optimize-order").checked, service_time_s: service ? number(service) : 0,
    });
    if (seq !== state.seq) return;
    Object.assign(views[0].overlay, { path: res.route.path, trajectory: null, temporary: null, driven: null, robot: null });
    views[0].setExplored(null);
    views[0].draw();
    drawGantt($("gantt"), res.schedule, res.makespan_s);
    $("gantt-text").textContent = ganttText(res.schedule, res.makespan_s);
    const r = res.route;
    body.dataset.missionStatus = r.status;
    const m = (v, d) => (v === null ? "-" : v.toFixed(d));
    status(`mission: ${r.status} (${r.reason}), ${m(r.length_m, 1)} m, ${m(res.makespan_s, 0)} s`, r.status !== "success");
  } catch (err) {
    if (seq !== state.seq) return;
    drawGantt($("gantt"), null, 0); // the chart of an earlier mission is not this one's
    $("gantt-text").textContent = ganttText(null, 0);
    body.dataset.missionStatus = "error";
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
  // one run at a time: the button waits for this one (or for a new plan or map, which drops it)
  const sim = ++state.simSeq;
  const current = () => sim === state.simSeq;
  $("simulate").disabled = true;
  body.dataset.simState = "running";
  try {
    let job = await api("/api/simulate", {
      map: state.map, start: state.start, goal: state.goal, planner: $("planner").value,
      // an empty box is the service's default (0 people, 3 obstacles): it was sent as "" and refused
      temporary: numberOrDefault($("sim-temporary").value), seed: numberOrDefault($("sim-seed").value),
      people: numberOrDefault($("sim-people").value), carts: numberOrDefault($("sim-carts").value),
      ...robotFields(),
    });
    while ((job.state === "queued" || job.state === "running") && current()) {
      if (job.progress === null || job.progress === 0) bar.removeAttribute("value"); // indeterminate
      else bar.value = job.progress;
      say(`simulating ... ${job.elapsed_s.toFixed(1)} s`);
      await sleep(300);
      job = await api(`/api/jobs/${job.id}`);
    }
    if (!current()) return;
    if (job.state !== "done") throw new Error(job.error || "simulation failed");
    await playBack(job.result, bar, say, current);
  } catch (err) {
    if (!current()) return;
    body.dataset.simState = "failed";
    say(err.message, true);
  } finally {
    if (current()) $("simulate").disabled = false;
  }
}

// play the run back on the main view; stops (leaving the map to its new owner) once current()
// is false
function playBack(result, bar, say, current) {
  const sim = result.simulation, run = sim.trajectory, v = views[0];
  const xy = run.x.map((x, i) => [x, run.y[i]]);
  const tEnd = run.t[run.t.length - 1] || 0;
  const speedup = Math.max(10, tEnd / 5); // the whole run in at most about 5 s
  v.setTemporary(result.temporary_mask);
  v.setExplored(null);
  const res = state.meta.resolution_m;
  const movers = sim.movers.map((m) => ({ track: m.track_m, radiusCells: m.radius_m / res, kind: m.kind }));
  const asked = result.mover_placement ? Object.values(result.mover_placement.requested).reduce((a, b) => a + b, 0) : 0;
  Object.assign(v.overlay, { driven: xy, robotRadiusCells: sim.robot_radius_m / res, movers, moverAt: 0 });
  body.dataset.simState = "playing";
  body.dataset.simStatus = sim.status;
  body.dataset.simMovers = String(movers.length);
  body.dataset.simContactsAtRest = String(sim.contacts_at_rest);
  body.dataset.simCusps = String(sim.cusps);
  body.dataset.simReverseS = String(sim.reverse_time_s);
  const backing = sim.cusps > 0 ? `, ${sim.reverse_time_s.toFixed(1)} s reversing` : "";
  return new Promise((resolve) => {
    const t0 = performance.now();
    const frame = (now) => {
      if (!current()) return resolve();
      // (a frame's timestamp can precede t0: the first one said t = -0.2 s)
      const t = Math.min(tEnd, Math.max(0, ((now - t0) / 1000) * speedup));
      let k = 0;
      while (k < run.t.length - 1 && run.t[k + 1] <= t) k++;
      Object.assign(v.overlay, { drivenUpTo: k + 1, robot: xy[k], moverAt: k });
      v.draw();
      bar.value = tEnd > 0 ? t / tEnd : 1;
      body.dataset.simProgress = bar.value.toFixed(3);
      const placed = movers.length < asked ? `${movers.length} of ${asked} movers placed` : `${movers.length} movers`;
      const crowd = asked ? `, ${placed}, ${sim.contacts_at_rest} walked into it at rest` : "";
      say(`${sim.status}: t = ${t.toFixed(1)} of ${tEnd.toFixed(1)} s, ${sim.replans} replans${backing}${crowd}`);
      if (t < tEnd) requestAnimationFrame(frame);
      else {
        body.dataset.simState = "played";
        resolve();
      }
    };
    requestAnimationFrame(frame);
  });
}

// ------------------------------------------------------------------ robot fields
// the turn radius and start heading are the trajectory's (and Simulate's): setting one ticks
// "trajectory"; while it is not ticked (a URL without trajectory=1) a hint says the plan ignores them
function robotSet() {
  const turn = $("turn-radius").value.trim();
  return (turn !== "" && Number(turn) !== 0) || $("start-heading").value.trim() !== "";
}

const robotHint = () => ($("robot-hint").hidden = $("show-trajectory").checked || !robotSet());

// ------------------------------------------------------------------ start
async function loadClicked() {
  try {
    if (!(await loadMap($("map-id").value.trim()))) return; // a later Load is on its way
    state.start = state.meta.default_start;
    state.goal = state.meta.default_goal;
    plan();
  } catch (err) {
    status(err.message, true);
  }
}

function wire() {
  $("planner").addEventListener("change", () => {
    // what was typed stays for the parameters the two planners share
    const typed = readForm($("params"), state.planners[state.formPlanner]);
    buildForm($("params"), state.planners[$("planner").value], typed);
    state.formPlanner = $("planner").value;
    plan();
  });
  $("params").addEventListener("change", plan);
  $("params").addEventListener("submit", (e) => e.preventDefault());
  $("compare").addEventListener("change", () => {
    $("view-b").hidden = !$("compare").checked;
    plan();
  });
  $("planner-b").addEventListener("change", plan);
  // the explored cells are asked for only while shown: ticking the box again replans to get them
  $("show-explored").addEventListener("change", () => {
    for (const v of views) (v.overlay.showExplored = $("show-explored").checked), v.draw();
    if ($("show-explored").checked) plan();
    else writeUrl(state, currentParams());
  });
  $("show-trajectory").addEventListener("change", () => {
    robotHint();
    plan();
  });
  for (const id of ["turn-radius", "start-heading"]) {
    $(id).addEventListener("change", () => {
      if (robotSet()) $("show-trajectory").checked = true;
      robotHint();
      plan();
    });
  }
  $("plan").addEventListener("click", plan);
  $("mission").addEventListener("click", mission);
  $("clear-stops").addEventListener("click", () => {
    state.stops = [];
    setMarks();
    for (const v of views) v.draw();
  });
  $("simulate").addEventListener("click", simulate);
  $("load-map").addEventListener("click", loadClicked);
  $("map-id").addEventListener("keydown", (e) => e.key === "Enter" && loadClicked());
  for (const what of ["start", "goal"]) {
    // the keyboard's way to place them: the cell typed as x,y, then Enter
    $(`${what}-cell`).addEventListener("keydown", (e) => {
      if (e.key !== "Enter") return;
      const { cell, problem } = cellParam(what, e.target.value);
      const { width = 0, height = 0 } = state.meta || {};
      if (problem) status(problem, true);
      else if (!(cell[0] >= 0 && cell[1] >= 0 && cell[0] < width && cell[1] < height)) {
        status(`${what} (${cell}) is off the map (${width} x ${height} cells)`, true);
      } else onCell(cell, what);
    });
  }
  $("fit-view").addEventListener("click", () => views.forEach((v) => v.layers && v.fit()));
  $("token-form").addEventListener("submit", (e) => e.preventDefault()); // Enter: the change below
  $("token").addEventListener("change", () => {
    setToken($("token").value.trim());
    if (state.map) plan();
    else start().catch(failed); // the first try was refused: try again with the token
  });
}

function failed(err) {
  status(err.message, true);
  if (err.status === 401) $("token").focus();
}

// the planners, the form from the URL, the map and its plan (again once a token is typed after a 401)
async function start() {
  const { planners } = await api("/api/planners");
  state.planners = {};
  for (const p of planners) state.planners[p.name] = p;
  for (const sel of [$("planner"), $("planner-b")]) sel.replaceChildren(...planners.map((p) => new Option(p.name, p.name)));
  $("planner").value = "astar";
  $("planner-b").value = Object.hasOwn(state.planners, "dijkstra") ? "dijkstra" : planners[0].name;
  const url = readUrl(state.planners);
  buildForm($("params"), state.planners[$("planner").value], url.params);
  state.formPlanner = $("planner").value;
  $("view-b").hidden = !$("compare").checked;
  robotHint();
  api("/api/maps")
    .then(({ maps }) => $("map-ids").replaceChildren(...maps.map((m) => new Option(m.id))))
    .catch(() => {}); // the list only helps typing
  if (!(await loadMap($("map-id").value.trim()))) return; // a Load clicked meanwhile
  // a start or goal the URL gives wrong is not replaced by the map's default
  state.start = url.start === undefined ? state.meta.default_start : url.start;
  state.goal = url.goal === undefined ? state.meta.default_goal : url.goal;
  setMarks();
  for (const v of views) v.draw();
  if (url.problems.length) return status(`not planned: ${url.problems.join("; ")}`, true);
  if (url.start && url.goal) await plan();
}

// for tests and automation: where a cell is on the main canvas
window.petropath = { cellToCanvas: (cell) => views[0].cellToCanvas(cell), state };

takeTokenFromUrl();
$("token").value = getToken();
wire();
start().catch(failed);
