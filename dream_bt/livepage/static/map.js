// The robot's map on a canvas: the occupancy layer (obstacles, navigable floor, frontier), one value map
// (recency V_T or semantic V_S) over it, and the marks: the base's path, the planned path, the robot, the
// cached target and the docking point. The layers arrive as PNG data URLs placed by the grid's origin and
// cell size (the picture's x along the map's x, its y upwards). Written for dream-bt, no library.
"use strict";

class MapView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.frame = null;
    this.images = {};
    this.occupancy = true;
    this.valueLayer = "none";
    this.drawn = 0;
    this.seq = 0;
  }

  setFrame(frame) {
    const seq = ++this.seq;
    this.frame = frame;
    if (!frame) { this.images = {}; this.draw(); return; }
    const names = Object.keys(frame.layers || {});
    const images = {};
    let pending = names.length;
    if (!pending) { this.images = images; this.draw(); return; }
    for (const name of names) {
      const img = new Image();
      img.onload = img.onerror = () => {
        if (--pending === 0 && seq === this.seq) { this.images = images; this.draw(); }
      };
      images[name] = img;
      img.src = frame.layers[name];
    }
  }

  setLayers(occupancy, valueLayer) {
    this.occupancy = occupancy;
    this.valueLayer = valueLayer;
    this.draw();
  }

  bounds() {
    // The grid's extent, grown to hold the robot, its path, the plan, the target and the docking point.
    const f = this.frame;
    const [x0, y0] = f.origin;
    let [minX, minY, maxX, maxY] = [x0, y0, x0 + f.size[0] * f.resolution, y0 + f.size[1] * f.resolution];
    const grow = ([x, y]) => {
      minX = Math.min(minX, x - 0.3); maxX = Math.max(maxX, x + 0.3);
      minY = Math.min(minY, y - 0.3); maxY = Math.max(maxY, y + 0.3);
    };
    for (const point of [f.pose, f.target, f.dock]) if (point) grow(point);
    for (const point of (f.path || []).concat(f.plan || [])) grow(point);
    return [minX, minY, maxX, maxY];
  }

  transform() {
    // Fit the bounds (plus a margin) into the canvas, keeping the aspect.
    const f = this.frame;
    const [minX, minY, maxX, maxY] = this.bounds();
    const scale = Math.min((this.canvas.width - 16) / (maxX - minX), (this.canvas.height - 16) / (maxY - minY));
    const ox = (this.canvas.width - (maxX - minX) * scale) / 2;
    const oy = (this.canvas.height - (maxY - minY) * scale) / 2;
    const px = (x) => ox + (x - minX) * scale;
    const py = (y) => this.canvas.height - oy - (y - minY) * scale;
    const [x0, y0] = f.origin;
    const w = f.size[0] * f.resolution;
    const h = f.size[1] * f.resolution;
    // The grid's picture: its left edge at x0, its top edge at y0 + h.
    return { scale, px, py, gridX: px(x0), gridY: py(y0 + h), gridW: w * scale, gridH: h * scale };
  }

  draw() {
    const ctx = this.ctx;
    ctx.fillStyle = "#8c9097"; // unknown cells: the occupancy layer leaves them transparent
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    const f = this.frame;
    if (!f || !f.size) {
      ctx.fillStyle = "#1d1f24";
      ctx.font = "13px sans-serif";
      ctx.fillText("no map yet", 16, 24);
      return;
    }
    const t = this.transform();
    ctx.imageSmoothingEnabled = false;
    const place = (img, alpha) => {
      if (!img || !img.complete || !img.naturalWidth) return;
      ctx.globalAlpha = alpha;
      ctx.drawImage(img, t.gridX, t.gridY, t.gridW, t.gridH);
      ctx.globalAlpha = 1;
    };
    if (this.occupancy) place(this.images.occupancy, 1);
    if (this.valueLayer !== "none") place(this.images[this.valueLayer], this.occupancy ? 0.75 : 1);
    this.marks(t);
    this.drawn += 1;
    this.canvas.dataset.frames = String(this.drawn);
  }

  line(points, t, style, width, dash) {
    if (!points || points.length < 2) return;
    const ctx = this.ctx;
    ctx.save();
    ctx.strokeStyle = style;
    ctx.lineWidth = width;
    ctx.setLineDash(dash || []);
    ctx.beginPath();
    points.forEach(([x, y], i) => (i ? ctx.lineTo(t.px(x), t.py(y)) : ctx.moveTo(t.px(x), t.py(y))));
    ctx.stroke();
    ctx.restore();
  }

  marks(t) {
    const f = this.frame;
    const ctx = this.ctx;
    this.line(f.path, t, "#3b7ddd", 2);
    this.line(f.plan, t, "#ff8c1a", 2.5, [6, 4]);
    if (f.dock) {
      ctx.fillStyle = "#22c55e";
      ctx.fillRect(t.px(f.dock[0]) - 5, t.py(f.dock[1]) - 5, 10, 10);
    }
    if (f.target) {
      const [x, y] = [t.px(f.target[0]), t.py(f.target[1])];
      ctx.fillStyle = "#e6194b";
      ctx.beginPath();
      for (let i = 0; i < 10; i++) {
        const r = i % 2 ? 3.5 : 8;
        const a = -Math.PI / 2 + (i * Math.PI) / 5;
        ctx.lineTo(x + r * Math.cos(a), y + r * Math.sin(a));
      }
      ctx.fill();
      if (f.label) {
        ctx.font = "bold 12px sans-serif";
        ctx.lineWidth = 3;
        ctx.strokeStyle = "#1d1f24"; // a dark outline: the label stays readable over the floor and the obstacles
        ctx.strokeText(f.label, x + 9, y - 6);
        ctx.fillStyle = "#fff";
        ctx.fillText(f.label, x + 9, y - 6);
      }
    }
    if (f.pose) {
      const [x, y, th] = [t.px(f.pose[0]), t.py(f.pose[1]), f.pose[2]];
      ctx.save();
      ctx.translate(x, y);
      ctx.rotate(-th);
      ctx.fillStyle = "#ffd400";
      ctx.strokeStyle = "#222";
      ctx.beginPath();
      ctx.moveTo(11, 0);
      ctx.lineTo(-7, 6);
      ctx.lineTo(-7, -6);
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
      ctx.restore();
    }
  }
}

window.MapView = MapView;
