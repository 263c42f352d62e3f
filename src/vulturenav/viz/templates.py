"""The HTML/JS templates of the replay and report pages (Python strings: no package data to ship).

They are ``string.Template``s filled in one pass (``substitute``) by ``viz.html``: ``$title`` (HTML-escaped
text), ``$data`` (JSON made inert inside a script element), ``$body`` (markup built from escaped parts).
A literal dollar sign in the page must be written ``$$``.
"""

from string import Template

REPLAY_TEMPLATE = Template(r"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>$title</title>
<style>
  body { font: 14px/1.4 system-ui, -apple-system, "Segoe UI", sans-serif; margin: 16px; color: #222; background: #fafafa; }
  h1 { font-size: 18px; margin: 0 0 4px; }
  .sub { color: #666; margin: 0 0 10px; }
  .wrap { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
  canvas { background: #ffffff; border: 1px solid #ccc; display: block; }
  .controls { display: flex; gap: 8px; align-items: center; margin: 8px 0; flex-wrap: wrap; }
  .controls input[type=range] { width: 420px; }
  button { min-width: 70px; padding: 3px 10px; }
  table { border-collapse: collapse; font-size: 13px; }
  td, th { padding: 2px 8px; border-bottom: 1px solid #e3e3e3; text-align: left; }
  td.num { text-align: right; font-variant-numeric: tabular-nums; }
  .outcome-reached { color: #17803d; font-weight: 600; }
  .outcome-other { color: #b3261e; font-weight: 600; }
  .legend { color: #555; font-size: 12px; max-width: 300px; }
  .legend span { display: inline-block; width: 12px; height: 12px; vertical-align: middle; margin-right: 4px; border: 1px solid #888; }
  #status { font-variant-numeric: tabular-nums; min-width: 260px; }
</style>
</head>
<body>
<h1 id="title">$title</h1>
<p class="sub" id="subtitle"></p>
<div class="wrap">
  <div>
    <canvas id="scene" width="720" height="720" aria-label="episode replay"></canvas>
    <div class="controls">
      <button id="play" type="button">Play</button>
      <input id="slider" type="range" min="0" max="0" step="1" value="0" aria-label="step">
      <label>speed
        <select id="speed">
          <option value="0.25">0.25×</option><option value="0.5">0.5×</option>
          <option value="1" selected>1×</option><option value="2">2×</option>
          <option value="4">4×</option><option value="8">8×</option><option value="16">16×</option>
        </select>
      </label>
      <label><input id="follow" type="checkbox"> follow robot</label>
    </div>
    <div id="status"></div>
  </div>
  <div>
    <h2 style="font-size:15px;margin:0 0 6px">Metrics</h2>
    <table id="metrics"></table>
    <h2 style="font-size:15px;margin:14px 0 6px">Events</h2>
    <ul id="events" style="margin:0;padding-left:18px"></ul>
    <h2 style="font-size:15px;margin:14px 0 6px">Legend</h2>
    <div class="legend">
      <div><span style="background:#1f77b4"></span>robot, path and sensor footprint</div>
      <div><span style="background:#d62728"></span>lidar rays that hit</div>
      <div><span style="background:#ff7f0e"></span>moving obstacles with trails</div>
      <div><span style="background:#2ca02c"></span>target (with its trail)</div>
      <div><span style="background:linear-gradient(90deg,#440154,#21918c,#fde725)"></span>candidate headings: dark = low cost; grey = infeasible</div>
      <div><span style="background:#dc143c"></span>chosen heading</div>
      <div style="margin-top:6px">Keys: space = play/pause, ←/→ = one step.</div>
    </div>
  </div>
</div>
<script id="episode-data" type="application/json">$data</script>
<script>
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("episode-data").textContent);
  const N = D.pose.length - 1;
  const canvas = document.getElementById("scene");
  const ctx = canvas.getContext("2d");
  const slider = document.getElementById("slider");
  const playBtn = document.getElementById("play");
  const speedSel = document.getElementById("speed");
  const follow = document.getElementById("follow");
  const status = document.getElementById("status");
  const [bx0, by0, bx1, by1] = D.bounds;
  const TRAIL = 20;
  let frame = 0, playing = false, timer = null, lastTick = 0, acc = 0;
  let gridImg = null;                          // an occupancy grid, drawn as one image
  if (D.grid) { gridImg = new Image(); gridImg.onload = () => draw(); gridImg.src = D.grid.png; }

  // canvas size follows the map's aspect ratio
  const aspect = Math.min(1.4, Math.max(0.35, (by1 - by0) / (bx1 - bx0)));
  canvas.height = Math.round(canvas.width * aspect);
  slider.max = String(N);

  function view() {
    const pad = 0.02 * Math.max(bx1 - bx0, by1 - by0);
    let x0 = bx0 - pad, y0 = by0 - pad, x1 = bx1 + pad, y1 = by1 + pad;
    if (follow.checked) {
      const p = D.pose[frame], h = 2.5 * D.sensor.range;
      x0 = p[0] - h; x1 = p[0] + h; y0 = p[1] - h * aspect; y1 = p[1] + h * aspect;
    }
    const s = Math.min(canvas.width / (x1 - x0), canvas.height / (y1 - y0));
    const ox = (canvas.width - s * (x1 - x0)) / 2, oy = (canvas.height - s * (y1 - y0)) / 2;
    return { s: s, X: (x) => ox + (x - x0) * s, Y: (y) => canvas.height - oy - (y - y0) * s };
  }

  const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  function viridis(u) {
    if (u < 0) return "rgba(150,150,150,0.7)";
    const x = Math.min(1, Math.max(0, u)) * (VIRIDIS.length - 1), i = Math.min(VIRIDIS.length - 2, Math.floor(x)), f = x - i;
    const c = VIRIDIS[i].map((v, k) => Math.round(v + f * (VIRIDIS[i + 1][k] - v)));
    return "rgb(" + c.join(",") + ")";
  }

  function disc(v, x, y, r, fill, stroke) {
    ctx.beginPath(); ctx.arc(v.X(x), v.Y(y), Math.max(1, r * v.s), 0, 2 * Math.PI);
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1; ctx.stroke(); }
  }

  function polyline(v, pts, colour, width, dash) {
    if (pts.length < 2) return;
    ctx.beginPath(); ctx.moveTo(v.X(pts[0][0]), v.Y(pts[0][1]));
    for (let k = 1; k < pts.length; k++) ctx.lineTo(v.X(pts[k][0]), v.Y(pts[k][1]));
    ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.setLineDash(dash || []); ctx.stroke(); ctx.setLineDash([]);
  }

  function star(v, x, y, r) {
    ctx.beginPath();
    for (let k = 0; k < 10; k++) {
      const a = Math.PI / 2 + k * Math.PI / 5, rr = (k % 2 ? 0.45 : 1) * r;
      const px = v.X(x) + rr * Math.cos(a), py = v.Y(y) - rr * Math.sin(a);
      k ? ctx.lineTo(px, py) : ctx.moveTo(px, py);
    }
    ctx.closePath(); ctx.fillStyle = "#2ca02c"; ctx.fill(); ctx.strokeStyle = "#000"; ctx.lineWidth = 1; ctx.stroke();
  }

  function draw() {
    const i = frame, v = view(), p = D.pose[i];
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = "#4d4d4d"; ctx.lineWidth = 1;
    ctx.strokeRect(v.X(bx0), v.Y(by1), (bx1 - bx0) * v.s, (by1 - by0) * v.s);
    if (gridImg && gridImg.complete && gridImg.naturalWidth) {
      const g = D.grid.extent; ctx.imageSmoothingEnabled = false;
      ctx.drawImage(gridImg, v.X(g[0]), v.Y(g[3]), (g[2] - g[0]) * v.s, (g[3] - g[1]) * v.s);
    }
    for (const poly of D.polygons) {            // static polygons and walls
      ctx.beginPath(); ctx.moveTo(v.X(poly[0][0]), v.Y(poly[0][1]));
      for (let k = 1; k < poly.length; k++) ctx.lineTo(v.X(poly[k][0]), v.Y(poly[k][1]));
      ctx.closePath(); ctx.fillStyle = "#8c8c8c"; ctx.fill(); ctx.strokeStyle = "#333"; ctx.stroke();
    }
    for (const c of D.circles) disc(v, c[0], c[1], c[2], "#8c8c8c", "#333");
    // sensor footprint
    ctx.beginPath();
    const R = D.sensor.range * v.s;
    if (D.sensor.fov_deg >= 360) ctx.arc(v.X(p[0]), v.Y(p[1]), R, 0, 2 * Math.PI);
    else {
      const half = D.sensor.fov_deg * Math.PI / 360;
      ctx.moveTo(v.X(p[0]), v.Y(p[1])); ctx.arc(v.X(p[0]), v.Y(p[1]), R, -(p[2] + half), -(p[2] - half)); ctx.closePath();
    }
    ctx.fillStyle = "rgba(31,119,180,0.07)"; ctx.fill(); ctx.strokeStyle = "rgba(31,119,180,0.5)"; ctx.stroke();
    // target trail and target
    const lo = Math.max(0, i - TRAIL);
    polyline(v, D.target.slice(lo, i + 1), "#2ca02c", 1.5, [3, 3]);
    star(v, D.target[i][0], D.target[i][1], 9);
    // moving obstacles with trails
    for (let k = 0; k < D.radii.length; k++) {
      const tr = []; for (let j = lo; j <= i; j++) tr.push(D.obstacles[j][k]);
      polyline(v, tr, "rgba(255,127,14,0.6)", 1.5);
      disc(v, D.obstacles[i][k][0], D.obstacles[i][k][1], D.radii[k], "rgba(255,127,14,0.9)", "#000");
    }
    // rays that hit
    const h = D.hits[i];
    ctx.strokeStyle = "rgba(214,39,40,0.35)"; ctx.lineWidth = 1;
    for (let k = 0; k < h.length; k += 2) {
      ctx.beginPath(); ctx.moveTo(v.X(p[0]), v.Y(p[1])); ctx.lineTo(v.X(h[k]), v.Y(h[k + 1])); ctx.stroke();
    }
    ctx.fillStyle = "#d62728";
    for (let k = 0; k < h.length; k += 2) ctx.fillRect(v.X(h[k]) - 1.5, v.Y(h[k + 1]) - 1.5, 3, 3);
    // path so far
    polyline(v, D.pose.slice(0, i + 1), "#1f77b4", 2);
    ctx.fillStyle = "#000"; ctx.fillRect(v.X(D.pose[0][0]) - 4, v.Y(D.pose[0][1]) - 4, 8, 8);
    // candidates and the chosen heading
    const L = 0.6 * D.sensor.range;
    const cand = D.cand[i];
    if (cand) {
      ctx.lineWidth = 1.2;
      for (let k = 0; k < cand.length; k++) {
        ctx.beginPath(); ctx.moveTo(v.X(p[0]), v.Y(p[1]));
        ctx.lineTo(v.X(p[0] + L * Math.cos(cand[k])), v.Y(p[1] + L * Math.sin(cand[k])));
        ctx.strokeStyle = viridis(D.cost[i][k]); ctx.stroke();
      }
    }
    if (D.chosen[i] !== null) {
      const a = D.chosen[i], Lc = (cand ? 1.25 : 0.6) * L;
      const ex = v.X(p[0] + Lc * Math.cos(a)), ey = v.Y(p[1] + Lc * Math.sin(a));
      ctx.beginPath(); ctx.moveTo(v.X(p[0]), v.Y(p[1])); ctx.lineTo(ex, ey);
      ctx.strokeStyle = "#dc143c"; ctx.lineWidth = 3; ctx.stroke();
      const ang = Math.atan2(ey - v.Y(p[1]), ex - v.X(p[0]));
      ctx.beginPath(); ctx.moveTo(ex, ey);
      ctx.lineTo(ex - 10 * Math.cos(ang - 0.4), ey - 10 * Math.sin(ang - 0.4));
      ctx.lineTo(ex - 10 * Math.cos(ang + 0.4), ey - 10 * Math.sin(ang + 0.4));
      ctx.closePath(); ctx.fillStyle = "#dc143c"; ctx.fill();
    }
    // the robot
    disc(v, p[0], p[1], D.radius, "#1f77b4", "#000");
    ctx.beginPath(); ctx.moveTo(v.X(p[0]), v.Y(p[1]));
    ctx.lineTo(v.X(p[0] + D.radius * Math.cos(p[2])), v.Y(p[1] + D.radius * Math.sin(p[2])));
    ctx.strokeStyle = "#fff"; ctx.lineWidth = 2; ctx.stroke();
    const mode = D.mode[i] ? " · " + D.mode[i] : "";
    status.textContent = "step " + i + " / " + N + " · t = " + D.t[i].toFixed(2) + " s" + mode;
    slider.value = String(i);
    canvas.dataset.frame = String(i);
  }

  function setFrame(i) { frame = Math.max(0, Math.min(N, i)); draw(); }
  function tick(now) {
    if (!playing) return;
    const dtMs = 1000 * D.meta.dt / parseFloat(speedSel.value);
    acc += now - lastTick; lastTick = now;
    let steps = Math.floor(acc / dtMs);
    if (steps > 0) { acc -= steps * dtMs; setFrame(frame + steps); }
    if (frame >= N) { pause(); return; }
    timer = requestAnimationFrame(tick);
  }
  function play() {
    if (frame >= N) setFrame(0);
    playing = true; playBtn.textContent = "Pause"; acc = 0; lastTick = performance.now();
    timer = requestAnimationFrame(tick);
  }
  function pause() { playing = false; playBtn.textContent = "Play"; if (timer) cancelAnimationFrame(timer); }

  playBtn.addEventListener("click", () => (playing ? pause() : play()));
  slider.addEventListener("input", () => { pause(); setFrame(parseInt(slider.value, 10)); });
  follow.addEventListener("change", draw);
  document.addEventListener("keydown", (e) => {
    if (e.target === slider) return;  // the slider handles its own arrows
    if (e.key === " ") { e.preventDefault(); playing ? pause() : play(); }
    else if (e.key === "ArrowRight") { pause(); setFrame(frame + 1); }
    else if (e.key === "ArrowLeft") { pause(); setFrame(frame - 1); }
  });

  // header, metrics and events
  const m = D.meta;
  document.getElementById("subtitle").textContent = (m.description ? m.description + " — " : "") +
    "outcome: " + m.outcome + " in " + m.steps + " steps";
  const table = document.getElementById("metrics");
  for (const [k, val] of Object.entries(D.metrics)) {
    const tr = document.createElement("tr"), a = document.createElement("td"), b = document.createElement("td");
    a.textContent = k.replace(/_/g, " ");
    if (typeof val === "number") { b.textContent = Number.isInteger(val) ? String(val) : val.toFixed(3); b.className = "num"; }
    else b.textContent = val === null ? "n/a" : String(val);
    if (k === "outcome") b.className = val === "reached" ? "outcome-reached" : "outcome-other";
    tr.append(a, b); table.append(tr);
  }
  const ev = document.getElementById("events");
  for (const e of (D.events.length ? D.events : ["none"])) { const li = document.createElement("li"); li.textContent = e; ev.append(li); }
  window.vulturenavReplay = { setFrame: setFrame, play: play, pause: pause, frames: N + 1 };
  setFrame(0);
})();
</script>
</body>
</html>
""")

REPORT_TEMPLATE = Template(r"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>$title</title>
<style>
  body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; margin: 20px auto; max-width: 1200px; color: #222; padding: 0 16px; }
  h1 { font-size: 20px; } h2 { font-size: 16px; margin-top: 28px; }
  table { border-collapse: collapse; font-size: 12.5px; margin: 8px 0; }
  th, td { padding: 3px 8px; border-bottom: 1px solid #e3e3e3; text-align: left; white-space: nowrap; }
  th { background: #f3f3f3; cursor: pointer; user-select: none; position: sticky; top: 0; }
  th.sorted-asc::after { content: " ▲"; } th.sorted-desc::after { content: " ▼"; }
  td.num { text-align: right; font-variant-numeric: tabular-nums; }
  .scroll { overflow-x: auto; }
  figure { display: inline-block; margin: 8px 12px 8px 0; vertical-align: top; }
  figure img, figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
  figcaption { font-size: 12px; color: #555; }
  .intro { color: #444; max-width: 900px; }
</style>
</head>
<body>
<h1>$title</h1>
$body
<script>
"use strict";
// click a column header to sort the table by it (numbers numerically, n/a last)
document.querySelectorAll("table.sortable").forEach(function (table) {
  table.querySelectorAll("th").forEach(function (th, col) {
    th.addEventListener("click", function () {
      const asc = !th.classList.contains("sorted-asc");
      table.querySelectorAll("th").forEach((h) => h.classList.remove("sorted-asc", "sorted-desc"));
      th.classList.add(asc ? "sorted-asc" : "sorted-desc");
      const body = table.tBodies[0], rows = Array.from(body.rows);
      const key = (r) => { const c = r.cells[col]; return c.dataset.v !== undefined ? c.dataset.v : c.textContent; };
      rows.sort(function (a, b) {
        const x = key(a), y = key(b), nx = parseFloat(x), ny = parseFloat(y);
        if (x === "" || y === "") return x === "" ? 1 : -1;
        const d = (!isNaN(nx) && !isNaN(ny)) ? nx - ny : String(x).localeCompare(String(y));
        return asc ? d : -d;
      });
      rows.forEach((r) => body.appendChild(r));
    });
  });
});
</script>
</body>
</html>
""")
