// The behavior tree as a graph in SVG: one box per node, depth to the right, children below their parent,
// elbow edges from parent to child. A node with children folds and unfolds on a click. Written for dream-bt
// (no library): the layout is rebuilt when the tree or a fold changes, and statuses only change attributes.
"use strict";

const SVG_NS = "http://www.w3.org/2000/svg";
const INDENT = 26;
const ROW = 26;
const BOX_H = 20;

function svg(tag, attrs, parent) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs || {})) el.setAttribute(k, v);
  if (parent) parent.appendChild(el);
  return el;
}

class TreeGraph {
  constructor(element) {
    this.svg = element;
    this.nodes = [];
    this.children = new Map();
    this.folded = new Set();
    this.groups = new Map();
    this.statuses = {};
    this.feedback = {};
    this.last = {};
  }

  setTree(nodes) {
    this.nodes = nodes || [];
    this.children = new Map();
    for (const node of this.nodes) {
      if (node.parent !== null && node.parent !== undefined) {
        if (!this.children.has(node.parent)) this.children.set(node.parent, []);
        this.children.get(node.parent).push(node);
      }
    }
    this.layout();
  }

  toggle(path) {
    if (this.folded.has(path)) this.folded.delete(path); else this.folded.add(path);
    this.layout();
  }

  visible() {
    // Pre-order over the nodes whose ancestors are all unfolded, with their depth.
    const roots = this.nodes.filter((n) => n.parent === null || n.parent === undefined);
    const out = [];
    const walk = (node, depth) => {
      out.push([node, depth]);
      if (this.folded.has(node.path)) return;
      for (const child of this.children.get(node.path) || []) walk(child, depth + 1);
    };
    for (const root of roots) walk(root, 0);
    return out;
  }

  layout() {
    while (this.svg.firstChild) this.svg.removeChild(this.svg.firstChild);
    this.groups = new Map();
    const rows = this.visible();
    const edges = svg("g", { class: "edges" }, this.svg);
    const where = new Map();
    let width = 300;
    rows.forEach(([node, depth], row) => {
      const x = 8 + depth * INDENT;
      const y = 6 + row * ROW;
      where.set(node.path, [x, y]);
      const parent = where.get(node.parent);
      if (parent) {
        const px = parent[0] + 8;
        const py = parent[1] + BOX_H;
        svg("path", { class: "edge", d: `M${px},${py} V${y + BOX_H / 2} H${x}` }, edges);
      }
      const kids = (this.children.get(node.path) || []).length;
      const g = svg("g", {
        class: "node" + (kids ? " parent" : ""), "data-path": node.path, "data-status": "IDLE",
        transform: `translate(${x},${y})`,
      }, this.svg);
      const label = node.name && node.name !== node.id ? `${node.name}` : node.id;
      const rect = svg("rect", { x: 0, y: 0, height: BOX_H, width: 10 }, g);
      const fold = kids ? (this.folded.has(node.path) ? "▸" : "▾") : "";
      const text = svg("text", { x: 6, y: BOX_H / 2 + 1 }, g);
      if (fold) svg("tspan", { class: "fold" }, text).textContent = fold + " ";
      svg("tspan", {}, text).textContent = label;
      if (label !== node.id) svg("tspan", { class: "kind", dx: 5 }, text).textContent = node.id;
      const boxW = Math.max(60, 7.2 * (label.length + (label !== node.id ? node.id.length * 0.85 + 1 : 0)) + 18);
      rect.setAttribute("width", boxW);
      const fb = svg("text", { class: "feedback", x: boxW + 8, y: BOX_H / 2 + 1 }, g);
      const title = svg("title", {}, g);
      title.textContent = `${node.path} (${node.category || ""} ${node.id})`;
      if (kids) g.addEventListener("click", () => this.toggle(node.path));
      this.groups.set(node.path, { g, fb });
      width = Math.max(width, x + boxW + 420);
    });
    this.svg.setAttribute("width", width);
    this.svg.setAttribute("height", 12 + rows.length * ROW);
    this.update(this.statuses, this.feedback, this.last);
  }

  update(statuses, feedback, last) {
    this.statuses = statuses || {};
    this.feedback = feedback || {};
    this.last = last || this.last || {};
    for (const [path, { g, fb }] of this.groups) {
      const status = this.statuses[path] || "IDLE";
      if (g.getAttribute("data-status") !== status) g.setAttribute("data-status", status);
      const was = this.last[path] || "";
      if (g.getAttribute("data-last") !== was) g.setAttribute("data-last", was);
      let text = this.feedback[path] || "";
      if (this.folded.has(path)) {
        const below = this.running(path);
        if (below) text = `… ${below}`;
      }
      if (text.length > 90) text = text.slice(0, 89) + "…";
      if (fb.textContent !== text) fb.textContent = text;
    }
  }

  running(path) {
    // The deepest running node under a folded one, so that a fold still says what runs inside it.
    let found = "";
    const walk = (p) => {
      for (const child of this.children.get(p) || []) {
        if (this.statuses[child.path] === "RUNNING") found = child.name || child.id;
        walk(child.path);
      }
    };
    walk(path);
    return found;
  }
}

window.TreeGraph = TreeGraph;
