// dream-bt's live page: the tree, the map, the camera and the timeline of a run, live (server-sent events
// from /api/stream) or finished (dream-bt view: everything from /api/hello, map snapshots from /api/viz/N).
// The timeline scrubs both: at a time T the tree shows each node's last status change up to T, and the map,
// camera and blackboard the last snapshot up to T. "live" follows the run again.
"use strict";

const $ = (id) => document.getElementById(id);
const page = {
  mode: "live", events: [], viz: [], result: null, latest: null, map: null, camera: null,
  follow: true, shownTime: 0, end: 0, vizCache: new Map(), vizShown: -1, was: {},
};
const tree = new TreeGraph($("tree"));
const map = new MapView($("map"));
window.dreamBT = page;

function fmt(t) { return `${(+t || 0).toFixed(1)} s`; }
function shortName(path) { return (path || "").split("/").pop(); }

// ------------------------------------------------------------------ what is shown
function showTree(statuses, feedback, last) { tree.update(statuses, feedback, last); }

function remember(last, e) {
  // A node's last status other than IDLE: what it did before the tree halted or reset it.
  if (e.event === "status" && e.to !== "IDLE") last[e.node] = e.to;
}

function showBlackboard(entries) {
  const body = $("blackboard").tBodies[0];
  body.textContent = "";
  for (const [key, value] of Object.entries(entries || {})) {
    const row = body.insertRow();
    row.insertCell().textContent = key;
    row.insertCell().textContent = value;
  }
}

function showCamera(cam) {
  for (const id of ["rgb", "depth", "detection"]) {
    const img = $(id);
    const src = cam && cam[id] ? cam[id] : "";
    if (src) img.src = src; else img.removeAttribute("src");
  }
  const box = $("box");
  if (cam && cam.box && cam.detection) {
    const [x0, y0, x1, y1] = cam.box;
    Object.assign(box.style, {
      display: "block", left: `${x0 * 100}%`, top: `${y0 * 100}%`,
      width: `${(x1 - x0) * 100}%`, height: `${(y1 - y0) * 100}%`,
    });
  } else box.style.display = "none";
  const answer = cam && cam.detection ? `${cam.query}: ${cam.answer || "(no verifier answer)"}` : "no detection yet";
  $("answer").textContent = answer;
  $("camera-time").textContent = cam ? `t = ${fmt(cam.t)}` : "";
}

function showMap(frame) {
  map.setFrame(frame);
  $("map-time").textContent = frame ? `t = ${fmt(frame.t)}` : "";
}

function showClock(t, tick) {
  $("clock").textContent = `t = ${fmt(t)}${tick !== undefined ? " · tick " + tick : ""}`;
}

// ------------------------------------------------------------------ the timeline
function endTime() {
  let end = page.end;
  if (page.events.length) end = Math.max(end, page.events[page.events.length - 1].t || 0);
  if (page.latest) end = Math.max(end, page.latest.t || 0);
  if (page.result && page.result.robot_time_s) end = Math.max(end, page.result.robot_time_s);
  return end;
}

function stateAt(t) {
  // Each node's last status change at or before t, and its feedback then.
  const statuses = {};
  const feedback = {};
  const was = {};
  let last = -1;
  for (let i = 0; i < page.events.length; i++) {
    const e = page.events[i];
    if ((e.t || 0) > t + 1e-9) break;
    last = i;
    if (e.event !== "status") continue;
    remember(was, e);
    statuses[e.node] = e.to;
    if (e.feedback) feedback[e.node] = e.feedback; else delete feedback[e.node];
  }
  return { statuses, feedback, last, was };
}

function snapshotAt(t) {
  let best = -1;
  for (let i = 0; i < page.viz.length; i++) if (page.viz[i].t <= t + 1e-9) best = i; else break;
  return best;
}

async function loadSnapshot(index) {
  let snap = page.vizCache.get(index);
  if (!snap) {
    const reply = await fetch(`/api/viz/${page.viz[index].i}`);
    if (!reply.ok) return null;
    snap = await reply.json();
    page.vizCache.set(index, snap);
  }
  return snap;
}

async function showSnapshot(index, t) {
  // The map, camera and blackboard of the last snapshot up to t; its feedback for the nodes running at t
  // (the event log has a node's feedback only where its status changed).
  if (index < 0) {
    page.vizShown = index;
    showMap(null); showCamera(null); showBlackboard({});
    return;
  }
  const snap = await loadSnapshot(index);
  if (!snap || page.follow || page.shownTime !== t) return;
  if (page.vizShown !== index) {
    page.vizShown = index;
    showMap(snap.map);
    showCamera(snap.camera);
    showBlackboard(snap.blackboard);
  }
  const { statuses, feedback, was } = stateAt(t);
  for (const [path, text] of Object.entries(snap.feedback || {})) {
    if (statuses[path] === "RUNNING") feedback[path] = text;
  }
  showTree(statuses, feedback, was);
}

function showAt(t) {
  page.shownTime = t;
  const { statuses, feedback, last, was } = stateAt(t);
  showTree(statuses, feedback, was);
  showClock(t);
  $("timeline-label").textContent = fmt(t);
  listEvents(last);
  showSnapshot(snapshotAt(t), t);
}

function showLatest() {
  const s = page.latest;
  if (s) {
    showTree(s.statuses, s.feedback, page.was);
    showBlackboard(s.blackboard);
    showClock(s.t, s.tick);
  } else {
    const { statuses, feedback } = stateAt(Infinity);
    showTree(statuses, feedback, page.was);
  }
  if (page.map) showMap(page.map);
  if (page.camera) showCamera(page.camera);
  page.vizShown = -2;
  const end = endTime();
  page.shownTime = end;
  $("timeline-label").textContent = fmt(end);
  listEvents(page.events.length - 1);
}

function updateSlider() {
  const slider = $("timeline");
  slider.max = String(Math.max(0.1, endTime()));
  if (page.follow) slider.value = slider.max;
}

function setFollow(on) {
  page.follow = on && page.mode === "live" && !page.result;
  $("live").classList.toggle("on", page.follow);
  $("live").disabled = page.mode !== "live" || !!page.result;
  if (page.follow) { updateSlider(); showLatest(); }
}

function listEvents(current) {
  const list = $("events");
  list.textContent = "";
  const from = Math.max(0, current - 150);
  const to = Math.min(page.events.length, current + 40);
  for (let i = from; i < to; i++) {
    const e = page.events[i];
    const li = document.createElement("li");
    if (e.event === "status") {
      li.className = `to-${e.to}`;
      li.textContent = `${fmt(e.t).padStart(9)}  ${shortName(e.node)}  ${e.from} → ${e.to}` +
        (e.feedback ? `  — ${e.feedback}` : "");
      li.title = e.node;
    } else {
      li.className = "note";
      li.textContent = `${fmt(e.t).padStart(9)}  note: ${e.message || ""}`;
    }
    if (i === current) li.classList.add("current");
    li.addEventListener("click", () => scrubTo(e.t || 0));
    list.appendChild(li);
  }
  const mark = list.querySelector(".current");
  if (mark) mark.scrollIntoView({ block: "nearest" });
}

function scrubTo(t) {
  setFollow(false);
  $("timeline").value = String(t);
  showAt(t);
}

// ------------------------------------------------------------------ the header
function showMode() {
  const badge = $("mode");
  const finished = page.result && page.mode === "live";
  badge.textContent = page.mode === "replay" ? "replay" : finished ? "finished" : "live";
  badge.className = "badge " + (page.mode === "replay" ? "replay" : finished ? "finished" : "live");
  const r = page.result;
  $("result").textContent = r ? `${r.status}${r.reason ? ": " + r.reason : ""}` : "";
  $("result").className = r ? r.status : "";
  document.body.dataset.mode = page.mode;
  document.body.dataset.finished = r ? "1" : "0";
}

// ------------------------------------------------------------------ the stream
function addEvents(events) {
  page.events.push(...events);
  for (const e of events) remember(page.was, e);
  updateSlider();
}

function connect() {
  const stream = new EventSource(`/api/stream?events=${page.events.length}`);
  stream.addEventListener("tree", (m) => { tree.setTree(JSON.parse(m.data).nodes || []); });
  stream.addEventListener("events", (m) => {
    addEvents(JSON.parse(m.data));
    if (!page.follow) listEvents(stateAt(page.shownTime).last);
  });
  stream.addEventListener("state", (m) => {
    page.latest = JSON.parse(m.data);
    updateSlider();
    if (page.follow) showLatest();
  });
  stream.addEventListener("map", (m) => { page.map = JSON.parse(m.data); if (page.follow) showMap(page.map); });
  stream.addEventListener("camera", (m) => {
    page.camera = JSON.parse(m.data);
    if (page.follow) showCamera(page.camera);
  });
  stream.addEventListener("viz", (m) => { page.viz.push(...JSON.parse(m.data)); });
  stream.addEventListener("result", (m) => {
    page.result = JSON.parse(m.data);
    stream.close();
    showMode();
    updateSlider();
    if (page.follow) { showLatest(); setFollow(false); }
  });
  stream.onerror = () => { if (page.result) stream.close(); };
}

async function main() {
  const hello = await (await fetch("/api/hello")).json();
  Object.assign(page, {
    mode: hello.mode, events: hello.events || [], viz: hello.viz || [], result: hello.result,
    latest: hello.state && hello.state.statuses ? hello.state : null, map: hello.map, camera: hello.camera,
  });
  for (const e of page.events) remember(page.was, e);
  $("title").textContent = hello.title ? `“${hello.title}”` : "";
  document.title = `dream-bt ${hello.mode}${hello.title ? ": " + hello.title : ""}`;
  tree.setTree((hello.tree && hello.tree.nodes) || []);
  showMode();
  $("timeline").addEventListener("input", (e) => scrubTo(parseFloat(e.target.value)));
  $("live").addEventListener("click", () => setFollow(true));
  for (const input of document.querySelectorAll("#layers input")) {
    input.addEventListener("change", () => {
      const value = document.querySelector("#layers input[name=value]:checked").dataset.layer;
      map.setLayers(document.querySelector("#layers [data-layer=occupancy]").checked, value);
    });
  }
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" || !page.events.length) return;
    const { last } = stateAt(page.shownTime);
    if (e.key === "ArrowLeft" && last > 0) scrubTo(page.events[last - 1].t || 0);
    if (e.key === "ArrowRight" && last + 1 < page.events.length) scrubTo(page.events[last + 1].t || 0);
  });
  updateSlider();
  if (page.mode === "live" && !page.result) {
    setFollow(true);
    connect();
  } else {
    setFollow(false);
    scrubTo(endTime());
  }
  document.body.dataset.ready = "1";
}

main();
