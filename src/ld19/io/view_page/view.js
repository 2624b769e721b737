// ld19 view: draws the newest scan from the server's WebSocket on a canvas, robot frame, forward up.
// The binary format is described once, in the docstring of ld19/io/view.py, and decoded here only, in decode().
// Flow control: the page sends "next" when it opens and after drawing each scan; the server answers with the
// newest scan, so a slow page skips to the latest one instead of falling behind.
"use strict";

const MAGIC = 0x3931444c; // "LD19" read as a little-endian uint32
const VIRIDIS = ["#440154", "#482878", "#3e4989", "#31688e", "#26828e", "#1f9e89", "#35b779", "#6ece58", "#b5de2b", "#fde725"];
const BUCKETS = VIRIDIS.length; // intensity 0..255 -> one of these colours
const LATENCIES_KEPT = 300;

// The page's own state, read by people in the console and by the browser test.
const view = {
  connected: false,
  hold: false, // paused (the space bar): the last scan stays drawn and no new one is asked for
  hello: null, // the server's hello message (source, model, behaviour window)
  received: 0, // scan messages received
  drawn: 0, // scans drawn
  skipped: 0, // scans the server skipped for this page (gaps in the sequence numbers)
  scan: null, // the last scan drawn, as decode() returns it
  nearest: null, // {range: m, bearing: rad (+ = left)} of the last scan drawn, or null
  rangeM: 0, // metres from the robot to the nearest canvas edge
  manualRange: 0, // the zoomed range in metres, 0 = automatic
  scale: 0, // CSS pixels per metre
  cx: 0, // the robot's position on the canvas, CSS pixels
  cy: 0,
  px: new Float32Array(0), // the drawn points' positions on the canvas, CSS pixels (NaN = not drawn)
  py: new Float32Array(0),
  latencies: [], // ms from the scan's completion in the pipeline to the end of its drawing, newest last
  status: "",
};
window.ld19view = view;

const canvas = document.getElementById("radar");
const statusLine = document.getElementById("status");
let socket = null;
let pending = null; // the newest message not yet drawn
let frameAsked = false;

/** One scan message -> {seq, stamp s, completed s, frequency Hz, n, lost, lostTotal, crc, rejected, twist, angle,
 *  range, intensity}; the layout is the table in ld19/io/view.py. Throws on a message of another format. */
function decode(buffer) {
  const d = new DataView(buffer);
  if (d.getUint32(0, true) !== MAGIC || d.getUint16(4, true) !== 1) throw new Error("not an ld19 view message");
  const header = d.getUint16(6, true);
  const n = d.getUint32(32, true);
  const flags = d.getUint32(60, true);
  return {
    seq: d.getUint32(8, true),
    stamp: d.getFloat64(12, true),
    completed: d.getFloat64(20, true),
    frequency: d.getFloat32(28, true),
    n,
    lost: d.getUint32(36, true),
    lostTotal: d.getUint32(40, true),
    crc: d.getUint32(44, true),
    rejected: d.getUint32(48, true),
    twist: flags & 1 ? { x: d.getFloat32(52, true), z: d.getFloat32(56, true), published: Boolean(flags & 2) } : null,
    angle: new Float32Array(buffer, header, n),
    range: new Float32Array(buffer, header + 4 * n, n),
    intensity: new Uint8Array(buffer, header + 8 * n, n),
  };
}

/** The nearest valid return of a scan: {range m, bearing rad}, or null when it has none. */
function nearestReturn(scan) {
  let best = -1;
  for (let i = 0; i < scan.n; i++) {
    const r = scan.range[i];
    if (r === r && (best < 0 || r < scan.range[best])) best = i;
  }
  return best < 0 ? null : { range: scan.range[best], bearing: scan.angle[best] };
}

/** Metres to show from the robot to the nearest edge: the zoom, or 1.15 x the 98th percentile range, rounded up. */
function autoRange(scan) {
  if (view.manualRange > 0) return view.manualRange;
  const valid = scan.range.filter((r) => r === r).sort();
  if (valid.length === 0) return view.rangeM || 4;
  return Math.max(1, Math.ceil(valid[Math.floor(0.98 * (valid.length - 1))] * 1.15));
}

/** Size the canvas to its box (device pixels) and set the robot's position and the scale (CSS px per metre). */
function layout(ctx, rangeM) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  view.rangeM = rangeM;
  view.cx = w / 2;
  view.cy = h / 2;
  view.scale = (Math.min(w, h) / 2 - 12) / rangeM;
  return { w, h };
}

/** A robot bearing (rad, CCW from forward) as a canvas angle (rad, clockwise from +x, y down). */
function canvasAngle(bearing) {
  return -Math.PI / 2 - bearing;
}

function niceStep(rangeM) {
  for (const step of [0.25, 0.5, 1, 2, 5]) if (rangeM / step <= 6) return step;
  return 10;
}

function drawGrid(ctx, w, h) {
  const { cx, cy, scale } = view;
  const step = niceStep(view.rangeM);
  const far = Math.hypot(w, h) / scale;
  ctx.strokeStyle = "#2c3540";
  ctx.fillStyle = "#6f7c89";
  ctx.lineWidth = 1;
  ctx.font = "11px system-ui, sans-serif";
  for (let r = step; r <= far; r += step) {
    ctx.beginPath();
    ctx.arc(cx, cy, r * scale, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.fillText(`${+r.toFixed(2)} m`, cx + 4, cy - r * scale - 3);
  }
  ctx.beginPath();
  ctx.moveTo(cx, 0);
  ctx.lineTo(cx, h);
  ctx.moveTo(0, cy);
  ctx.lineTo(w, cy);
  ctx.stroke();
  ctx.fillText("left (+y)", 6, cy - 5);
  ctx.textAlign = "right";
  ctx.fillText("forward (+x)", cx - 4, 14);
  ctx.fillText("right (−y)", w - 6, cy - 5);
  ctx.textAlign = "left";
}

function drawWindow(ctx, scan, behaviour) {
  const { cx, cy, scale } = view;
  const half = behaviour.scan_angle / 2;
  let blocked = false;
  for (let i = 0; i < scan.n; i++) {
    if (Math.abs(scan.angle[i]) <= half && scan.range[i] <= behaviour.threshold) blocked = true;
  }
  ctx.beginPath();
  ctx.moveTo(cx, cy);
  ctx.arc(cx, cy, behaviour.threshold * scale, canvasAngle(half), canvasAngle(-half));
  ctx.closePath();
  ctx.fillStyle = blocked ? "rgba(230, 60, 60, 0.25)" : "rgba(120, 160, 200, 0.18)";
  ctx.strokeStyle = blocked ? "#e63c3c" : "#78a0c8";
  ctx.fill();
  ctx.stroke();
  ctx.setLineDash([4, 4]);
  ctx.beginPath();
  for (const b of [behaviour.half_angle, -behaviour.half_angle]) {
    ctx.moveTo(cx, cy);
    ctx.lineTo(cx - Math.sin(b) * behaviour.threshold * scale, cy - Math.cos(b) * behaviour.threshold * scale);
  }
  ctx.stroke();
  ctx.setLineDash([]);
}

/** The twist: an arrow as long as the distance driven in 2 s, an arc as far as the turn in 1 s (+ = left). */
function drawTwist(ctx, twist) {
  const { cx, cy, scale } = view;
  ctx.strokeStyle = ctx.fillStyle = twist.published ? "#4dd0e1" : "#2a7480";
  ctx.lineWidth = 3;
  const tip = cy - twist.x * 2 * scale;
  ctx.beginPath();
  ctx.moveTo(cx, cy);
  ctx.lineTo(cx, tip);
  ctx.stroke();
  if (Math.abs(twist.x) > 1e-3) arrowHead(ctx, cx, tip, twist.x > 0 ? -Math.PI / 2 : Math.PI / 2);
  const turn = Math.max(-Math.PI, Math.min(Math.PI, twist.z));
  if (Math.abs(turn) > 1e-3) {
    const r = 0.25 * scale;
    const end = canvasAngle(turn);
    ctx.beginPath();
    ctx.arc(cx, cy, r, canvasAngle(0), end, turn > 0);
    ctx.stroke();
    arrowHead(ctx, cx + r * Math.cos(end), cy + r * Math.sin(end), end + (turn > 0 ? -Math.PI / 2 : Math.PI / 2));
  }
  ctx.lineWidth = 1;
}

/** The goal of a behaviour that steers to one (x forward, y left, m, robot frame): a gold ring with a cross. */
function drawGoal(ctx, goal) {
  const { cx, cy, scale } = view;
  const gx = cx - goal[1] * scale, gy = cy - goal[0] * scale;
  ctx.strokeStyle = "#ffc107";
  ctx.lineWidth = 3;
  ctx.beginPath();
  ctx.arc(gx, gy, 8, 0, 2 * Math.PI);
  ctx.moveTo(gx - 12, gy);
  ctx.lineTo(gx + 12, gy);
  ctx.moveTo(gx, gy - 12);
  ctx.lineTo(gx, gy + 12);
  ctx.stroke();
  ctx.lineWidth = 1;
}

function arrowHead(ctx, x, y, dir) {
  ctx.beginPath();
  ctx.moveTo(x + 9 * Math.cos(dir), y + 9 * Math.sin(dir));
  ctx.lineTo(x + 7 * Math.cos(dir + 2.4), y + 7 * Math.sin(dir + 2.4));
  ctx.lineTo(x + 7 * Math.cos(dir - 2.4), y + 7 * Math.sin(dir - 2.4));
  ctx.closePath();
  ctx.fill();
}

/** The points, one colour at a time (intensity buckets), each a 3 x 3 px square; their positions go to view.px/py. */
function drawPoints(ctx, scan) {
  const { cx, cy, scale } = view;
  if (view.px.length !== scan.n) {
    view.px = new Float32Array(scan.n);
    view.py = new Float32Array(scan.n);
  }
  const byBucket = Array.from({ length: BUCKETS }, () => []);
  for (let i = 0; i < scan.n; i++) {
    const r = scan.range[i];
    view.px[i] = cx - r * Math.sin(scan.angle[i]) * scale;
    view.py[i] = cy - r * Math.cos(scan.angle[i]) * scale;
    if (r === r) byBucket[Math.min(BUCKETS - 1, Math.floor((scan.intensity[i] * BUCKETS) / 256))].push(i);
  }
  byBucket.forEach((indices, b) => {
    ctx.fillStyle = VIRIDIS[b];
    for (const i of indices) ctx.fillRect(view.px[i] - 1.5, view.py[i] - 1.5, 3, 3);
  });
}

function drawRobot(ctx) {
  const { cx, cy } = view;
  ctx.fillStyle = "#f0f4f8";
  ctx.beginPath();
  ctx.moveTo(cx, cy - 8);
  ctx.lineTo(cx - 5, cy + 5);
  ctx.lineTo(cx + 5, cy + 5);
  ctx.closePath();
  ctx.fill();
}

function draw(scan) {
  const ctx = canvas.getContext("2d");
  const { w, h } = layout(ctx, autoRange(scan));
  ctx.fillStyle = "#101418";
  ctx.fillRect(0, 0, w, h);
  drawGrid(ctx, w, h);
  const behaviour = view.hello && view.hello.behaviour;
  if (behaviour && behaviour.threshold !== undefined) drawWindow(ctx, scan, behaviour); // a sector only if it has one
  drawPoints(ctx, scan);
  if (behaviour && behaviour.goal) drawGoal(ctx, behaviour.goal);
  if (scan.twist) drawTwist(ctx, scan.twist);
  drawRobot(ctx);
}

function degrees(rad) {
  return (rad * 180) / Math.PI;
}

function statusText(scan, latency) {
  const near = view.nearest;
  const side = near && (near.bearing > 0 ? "left" : near.bearing < 0 ? "right" : "ahead");
  const parts = [
    `${scan.frequency.toFixed(1)} Hz`,
    `${scan.n} points`,
    `lost ${scan.lost} packets (${scan.lostTotal} in all)`,
    `CRC failures ${scan.crc}`,
    near ? `nearest ${near.range.toFixed(2)} m at ${Math.abs(degrees(near.bearing)).toFixed(1)}° ${side}` : "nearest: none",
    `${latency.toFixed(0)} ms`,
  ];
  const behaviour = view.hello && view.hello.behaviour;
  if (behaviour && scan.twist) {
    const t = scan.twist;
    parts.push(`${behaviour.name}: ${t.x.toFixed(2)} m/s, ${t.z >= 0 ? "+" : ""}${t.z.toFixed(2)} rad/s`);
  }
  return parts.join(" · ");
}

function frame() {
  frameAsked = false;
  if (pending === null || view.hold) return;
  const scan = decode(pending);
  pending = null;
  if (view.scan && scan.seq > view.scan.seq + 1) view.skipped += scan.seq - view.scan.seq - 1;
  view.nearest = nearestReturn(scan);
  draw(scan);
  view.scan = scan;
  view.drawn += 1;
  const latency = performance.timeOrigin + performance.now() - scan.completed * 1000;
  view.latencies.push(latency);
  if (view.latencies.length > LATENCIES_KEPT) view.latencies.shift();
  view.status = statusText(scan, latency);
  statusLine.textContent = view.status;
  if (socket && socket.readyState === WebSocket.OPEN) socket.send("next");
}

function onMessage(event) {
  if (typeof event.data === "string") {
    view.hello = JSON.parse(event.data);
    document.title = `ld19 view: ${view.hello.source}`;
    document.getElementById("title").textContent = `ld19 view · ${view.hello.source}`;
    return;
  }
  if (pending !== null) view.skipped += 1;
  pending = event.data;
  view.received += 1;
  askFrame();
}

function askFrame() {
  if (!frameAsked) {
    frameAsked = true;
    requestAnimationFrame(frame);
  }
}

function connect() {
  socket = new WebSocket(`ws://${location.host}/ws`);
  socket.binaryType = "arraybuffer";
  socket.onopen = () => {
    view.connected = true;
    socket.send("next");
  };
  socket.onmessage = onMessage;
  socket.onclose = () => {
    view.connected = false;
    statusLine.textContent = `disconnected: retrying… ${view.status}`;
    setTimeout(connect, 1000);
  };
}

function zoom(factor) {
  view.manualRange = Math.min(50, Math.max(0.5, (view.manualRange || view.rangeM || 4) * factor));
  if (view.scan) draw(view.scan);
}

canvas.addEventListener("wheel", (e) => {
  e.preventDefault();
  zoom(e.deltaY > 0 ? 1.25 : 0.8);
});
window.addEventListener("keydown", (e) => {
  if (e.key === "+" || e.key === "=") zoom(0.8);
  else if (e.key === "-") zoom(1.25);
  else if (e.key === " ") {
    view.hold = !view.hold;
    if (!view.hold) askFrame();
  } else if (e.key === "0") {
    view.manualRange = 0;
    if (view.scan) draw(view.scan);
  }
});
window.addEventListener("resize", () => view.scan && draw(view.scan));
connect();
