// The console's state in the URL: read once on load (a bad value is named, never replaced by a
// default), written back after every plan. The token is not part of it (token.js).
import { number } from "./form.js";

const $ = (id) => document.getElementById(id);

// "x,y" as a cell: two integers (an empty "start=," is not (0, 0), 1e23 is not a cell number)
export function cellParam(name, text) {
  const parts = text.split(",");
  const cell = parts.length === 2 && parts.every((t) => /^\s*-?\d+\s*$/.test(t)) ? parts.map(Number) : null;
  return cell && cell.every(Number.isSafeInteger) ? { cell } : { problem: `${name} '${text}' is not x,y` };
}

// fill the form from the URL; returns {start, goal, params, problems}: start and goal undefined
// when not given, null when not a cell; problems names every value that was not taken
export function readUrl(planners) {
  const q = new URLSearchParams(location.search);
  const known = (name) => Object.hasOwn(planners, name); // "constructor" is not a planner
  const problems = [];
  if (q.get("map")) $("map-id").value = q.get("map");
  if (q.has("planner")) {
    if (known(q.get("planner"))) $("planner").value = q.get("planner");
    else problems.push(`unknown planner '${q.get("planner")}'`);
  }
  if (q.has("compare")) {
    if (known(q.get("compare"))) {
      $("compare").checked = true;
      $("planner-b").value = q.get("compare");
    } else problems.push(`unknown planner '${q.get("compare")}' (compare)`);
  }
  const plannerOk = !q.has("planner") || known(q.get("planner")); // else its parameters are not known
  const params = {};
  const names = new Set(planners[$("planner").value].params.map((p) => p.name));
  for (const [k, v] of q) {
    if (!k.startsWith("p.") || v.trim() === "") continue;
    if (names.has(k.slice(2))) params[k.slice(2)] = v === "none" ? null : number(v);
    else if (plannerOk) problems.push(`unknown parameter '${k}' for ${$("planner").value}`);
  }
  if (q.get("explored") === "0") $("show-explored").checked = false;
  if (q.get("trajectory") === "1") $("show-trajectory").checked = true;
  if (q.get("turn")) $("turn-radius").value = q.get("turn");
  if (q.get("heading")) $("start-heading").value = q.get("heading");
  const cells = {};
  for (const key of ["start", "goal"]) {
    if (!q.has(key)) continue;
    const { cell, problem } = cellParam(key, q.get(key));
    cells[key] = cell || null;
    if (problem) problems.push(problem);
  }
  return { start: cells.start, goal: cells.goal, params, problems };
}

export function writeUrl(state, params) {
  const q = new URLSearchParams();
  if (state.map) q.set("map", state.map);
  if (state.start) q.set("start", state.start.join(","));
  if (state.goal) q.set("goal", state.goal.join(","));
  q.set("planner", $("planner").value);
  if ($("compare").checked) q.set("compare", $("planner-b").value);
  if (!$("show-explored").checked) q.set("explored", "0");
  if ($("show-trajectory").checked) q.set("trajectory", "1");
  const turn = $("turn-radius").value.trim();
  if (turn && Number(turn) !== 0) q.set("turn", turn);
  if ($("start-heading").value.trim()) q.set("heading", $("start-heading").value.trim());
  for (const [k, v] of Object.entries(params)) q.set(`p.${k}`, v === null ? "none" : String(v));
  history.replaceState(null, "", `?${q}`);
}
