// One canvas showing the map and what was planned on it, with zoom (wheel) and pan (drag).
// Map pixels are cells: cell (x, y) covers [x, x+1) x [y, y+1), row 0 at the top.
import { decodeBytes, unpackMask } from "./api.js";

export const PATH_COLOUR = [230, 0, 180]; // magenta: used for nothing else, so tests can find it
const COLOURS = {
  free: [255, 255, 255], blocked: [55, 60, 66], inflation: [255, 214, 170],
  explored: [150, 190, 235], temporary: [220, 40, 40],
};
const MOVER_COLOURS = { person: "#8e24aa", cart: "#ef6c00" }; // people and carts in a simulation's playback
const MAX_SCALE = 64; // px per cell; zooming out stops at 1/8 of the scale that fits the map
const css = (c, a = 1) => `rgba(${c[0]},${c[1]},${c[2]},${a})`;

function maskImage(w, h, mask, colour, alpha = 255) {
  const img = new ImageData(w, h);
  for (let i = 0; i < w * h; i++) {
    if (!mask[i]) continue;
    img.data.set(colour, 4 * i);
    img.data[4 * i + 3] = alpha;
  }
  return img;
}

function toCanvas(img) {
  const c = document.createElement("canvas");
  c.width = img.width;
  c.height = img.height;
  c.getContext("2d").putImageData(img, 0, 0);
  return c;
}

// speed in [0, vmax] -> blue (slow) .. green .. yellow (fast)
export function speedColour(v, vmax) {
  const t = Math.max(0, Math.min(1, vmax > 0 ? v / vmax : 0));
  return t < 0.5 ? [0, Math.round(510 * t), Math.round(255 * (1 - 2 * t))] : [Math.round(510 * (t - 0.5)), 200, 0];
}

export class MapView {
  constructor(canvas, { onCell } = {}) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.onCell = onCell;
    this.layers = null;
    this.scale = 1;
    this.offset = [0, 0];
    this.overlay = {};
    this.listen();
  }

  setMap(meta, grid) {
    this.meta = meta;
    const { width: w, height: h } = grid;
    const base = new ImageData(w, h);
    const blocked = unpackMask(grid.blocked);
    const inflation = unpackMask(grid.inflation);
    const cost = grid.cost ? decodeBytes(grid.cost.levels_base64) : null;
    for (let i = 0; i < w * h; i++) {
      let c = blocked[i] ? COLOURS.blocked : inflation[i] ? COLOURS.inflation : COLOURS.free;
      if (cost && !blocked[i] && cost[i]) c = [c[0] - cost[i] / 3, c[1] - cost[i] / 5, c[2]]; // costlier: bluer
      base.data.set(c, 4 * i);
      base.data[4 * i + 3] = 255;
    }
    this.layers = { w, h, base: toCanvas(base) };
    this.fit();
  }

  fitScale() {
    return Math.min(this.canvas.width / this.layers.w, this.canvas.height / this.layers.h);
  }

  fit() {
    const { w, h } = this.layers;
    this.scale = this.fitScale();
    this.offset = [(this.canvas.width - w * this.scale) / 2, (this.canvas.height - h * this.scale) / 2];
    this.draw();
  }

  // a packed mask of this map's shape as an image (null: none, or a mask of another map)
  maskCanvas(packed, colour, alpha) {
    const { w, h } = this.layers;
    if (!packed || packed.shape[0] !== h || packed.shape[1] !== w) return null;
    return toCanvas(maskImage(w, h, unpackMask(packed), colour, alpha));
  }

  setExplored(packed) {
    this.overlay.explored = this.maskCanvas(packed, COLOURS.explored, 150);
  }

  setTemporary(packed) {
    this.overlay.temporary = this.maskCanvas(packed, COLOURS.temporary, 200);
  }

  // world metres -> map pixels (cells)
  worldToPx([x, y]) {
    const { origin_m: o, resolution_m: r, height } = this.meta;
    return [(x - o[0]) / r, height - (y - o[1]) / r];
  }

  draw() {
    const { ctx, canvas, layers } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!layers) return;
    ctx.setTransform(this.scale, 0, 0, this.scale, this.offset[0], this.offset[1]);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(layers.base, 0, 0);
    const o = this.overlay;
    if (o.explored && o.showExplored) ctx.drawImage(o.explored, 0, 0);
    if (o.temporary) ctx.drawImage(o.temporary, 0, 0);
    const lw = Math.max(3 / this.scale, 0.6); // 0.6 of a cell, and at least 3 screen pixels
    // with a trajectory: a wide band coloured by speed under a thin path line
    // (at least 28 screen pixels: wider than the start and goal markers, so its slow ends show)
    if (o.trajectory) this.speedLine(o.trajectory, Math.max(2.5 * lw, 28 / this.scale));
    const pathWidth = o.trajectory ? 0.5 * lw : lw;
    if (o.path && o.path.length > 1) this.polyline(o.path.map(([x, y]) => [x + 0.5, y + 0.5]), css(PATH_COLOUR), pathWidth);
    if (o.driven) this.polyline(o.driven.slice(0, o.drivenUpTo).map((p) => this.worldToPx(p)), "#1e88e5", lw);
    if (o.robot) this.disc(this.worldToPx(o.robot), o.robotRadiusCells, "#1565c0");
    // people and carts where they are at the robot's current instant
    for (const m of (o.robot && o.movers) || []) {
      this.disc(this.worldToPx(m.track[o.moverAt]), m.radiusCells, MOVER_COLOURS[m.kind] || "#6a1b9a");
    }
    for (const s of o.stops || []) this.marker(s, "#ff9800");
    if (o.start) this.marker(o.start, "#2e7d32");
    if (o.goal) this.marker(o.goal, "#c62828");
  }

  polyline(pts, colour, width) {
    const ctx = this.ctx;
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.lineJoin = "round";
    ctx.beginPath();
    pts.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    ctx.stroke();
  }

  // the magnitude: a robot that cannot pivot reverses with negative speeds
  speedLine({ xy_m: xy, speed_mps: v }, width) {
    const vmax = Math.max(...v.map(Math.abs), 1e-9);
    for (let i = 1; i < xy.length; i++) {
      const c = speedColour(Math.abs(v[i - 1] + v[i]) / 2, vmax);
      this.polyline([this.worldToPx(xy[i - 1]), this.worldToPx(xy[i])], css(c), width);
    }
  }

  disc([x, y], r, colour) {
    const ctx = this.ctx;
    ctx.fillStyle = colour;
    ctx.beginPath();
    ctx.arc(x, y, Math.max(r, 2 / this.scale), 0, 2 * Math.PI);
    ctx.fill();
  }

  marker([x, y], colour) {
    this.disc([x + 0.5, y + 0.5], 6 / this.scale, colour);
  }

  // canvas pixel -> cell (x, y), or null outside the map
  cellAt(px, py) {
    const x = Math.floor((px - this.offset[0]) / this.scale);
    const y = Math.floor((py - this.offset[1]) / this.scale);
    return this.layers && x >= 0 && y >= 0 && x < this.layers.w && y < this.layers.h ? [x, y] : null;
  }

  // screen position of the centre of a cell (for tests and tooltips)
  cellToCanvas([x, y]) {
    return [this.offset[0] + (x + 0.5) * this.scale, this.offset[1] + (y + 0.5) * this.scale];
  }

  // zoom by k about canvas pixel (mx, my), the scale kept between fitScale() / 8 and MAX_SCALE
  zoom(k, mx, my) {
    const fit = this.fitScale();
    const scale = Math.min(Math.max(MAX_SCALE, fit), Math.max(fit / 8, this.scale * k));
    const f = scale / this.scale;
    this.offset = [mx - (mx - this.offset[0]) * f, my - (my - this.offset[1]) * f];
    this.scale = scale;
    this.draw();
  }

  listen() {
    const c = this.canvas;
    let drag = null;
    c.addEventListener("contextmenu", (e) => e.preventDefault());
    c.addEventListener("wheel", (e) => {
      e.preventDefault();
      if (this.layers) this.zoom(e.deltaY < 0 ? 1.25 : 0.8, e.offsetX, e.offsetY);
    });
    c.addEventListener("mousedown", (e) => (drag = { x: e.offsetX, y: e.offsetY, o: [...this.offset], moved: false }));
    c.addEventListener("mousemove", (e) => {
      if (!drag || e.buttons !== 1) return;
      const dx = e.offsetX - drag.x, dy = e.offsetY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 4) drag.moved = true;
      if (drag.moved) {
        this.offset = [drag.o[0] + dx, drag.o[1] + dy];
        this.draw();
      }
    });
    c.addEventListener("mouseup", (e) => {
      const moved = drag && drag.moved;
      drag = null;
      if (moved || !this.onCell || (e.button !== 0 && e.button !== 2)) return; // not the middle button
      const cell = this.cellAt(e.offsetX, e.offsetY);
      if (cell) this.onCell(cell, e.button === 2 ? "goal" : e.shiftKey ? "stop" : "start");
    });
  }
}
