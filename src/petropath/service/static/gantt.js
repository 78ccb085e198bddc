// The mission's schedule as a Gantt chart: one bar per drive and per service, on a time axis.
export function drawGantt(canvas, schedule, makespan) {
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!schedule || !schedule.length || !(makespan > 0)) return;
  const pad = 4, w = canvas.width - 2 * pad, rowH = (canvas.height - 20) / 2;
  const x = (t) => pad + (w * t) / makespan;
  for (const row of schedule) {
    const y = row.kind === "drive" ? 2 : 2 + rowH;
    ctx.fillStyle = row.kind === "drive" ? (row.leg % 2 ? "#42a5f5" : "#1e88e5") : "#ffa726";
    ctx.fillRect(x(row.start_s), y, Math.max(1, x(row.end_s) - x(row.start_s)), rowH - 4);
  }
  ctx.fillStyle = "#333";
  ctx.font = "11px sans-serif";
  ctx.fillText("drive", pad, rowH - 6);
  ctx.fillText("service", pad, 2 * rowH - 6);
  ctx.fillText("0 s", pad, canvas.height - 4);
  const end = `${makespan.toFixed(0)} s`;
  ctx.fillText(end, canvas.width - pad - ctx.measureText(end).width, canvas.height - 4);
}

// the same schedule in words, for the chart's text alternative
export function ganttText(schedule, makespan) {
  if (!schedule || !schedule.length) return "no mission planned";
  const s = (t) => (Number.isFinite(t) ? `${t.toFixed(0)} s` : "never");
  const rows = schedule.map((r) =>
    r.kind === "drive" ? `leg ${r.leg + 1}: drive ${s(r.start_s)} to ${s(r.end_s)}` : `service ${s(r.start_s)} to ${s(r.end_s)}`,
  );
  return `mission schedule, ${s(makespan)} in all: ${rows.join("; ")}`;
}
