// The metrics table and the captions. Every row belongs to one route: with "trajectory" ticked the
// planner's grid path ("path ...") and the timed trajectory ("trajectory ...") get rows of their
// own, since the trajectory (Hybrid A* for a robot that cannot pivot) is not the path's length.
const fmt = (v, d = 2) => (v === null || v === undefined ? "-" : typeof v === "number" ? v.toFixed(d) : v);
const pathMetric = (r, key, d) => fmt(r.rec.metrics && r.rec.metrics[key], d);
const trajMetric = (r, key, d) => (r.traj ? fmt(r.traj[key], d) : "-");

const PLAIN = [
  ["length m", (r) => fmt(r.rec.length_m)],
  ["turns", (r) => pathMetric(r, "turns", 0)],
  ["travel time s", (r) => pathMetric(r, "travel_time_s", 1)],
];
const WITH_TRAJECTORY = [
  ["path length m", (r) => fmt(r.rec.length_m)],
  ["path turns", (r) => pathMetric(r, "turns", 0)],
  ["trajectory", (r) => (r.traj ? r.traj.status : r.trajFailed ? r.trajFailed.status : "-")],
  ["trajectory length m", (r) => trajMetric(r, "length_m")],
  ["trajectory stops", (r) => trajMetric(r, "stops", 0)],
  ["travel time s", (r) => trajMetric(r, "travel_time_s", 1)],
];

// results: one {rec, traj, trajFailed} or null (refused) per view; names: their planners
export function showMetrics(table, captions, results, names, withTrajectory) {
  const rows = [
    ["planner", (r) => r.rec.planner],
    ["status", (r) => r.rec.status],
    ...(withTrajectory ? WITH_TRAJECTORY : PLAIN),
    ["planning ms", (r) => fmt(1000 * r.rec.time_s, 1)],
    ["expanded", (r) => fmt(r.rec.expanded, 0)],
  ];
  table.replaceChildren(
    ...rows.map(([name, get]) => {
      const tr = document.createElement("tr");
      tr.insertCell().textContent = name;
      for (const r of results) tr.insertCell().textContent = r ? get(r) : name === "planner" ? "-" : "error";
      return tr;
    }),
  );
  const caption = (r, i) => {
    if (!r) return `${names[i]}: error`;
    const traj = r.traj ? `, trajectory ${fmt(r.traj.length_m)} m` : "";
    return `${r.rec.planner}: path ${fmt(r.rec.length_m)} m${traj}`;
  };
  captions.forEach((el, i) => (el.textContent = i < results.length ? caption(results[i], i) : ""));
}
