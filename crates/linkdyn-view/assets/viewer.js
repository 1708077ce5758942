"use strict";
// linkdyn viewer: draws joints and bodies from the embedded scene (no mechanism-specific
// geometry here). window.linkdynViewer is the hook the browser test drives.
(function () {
  const D = JSON.parse(document.getElementById("linkdyn-data").textContent);
  function bytes(s) {
    const b = atob(s), u = new Uint8Array(b.length);
    for (let i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
    return u.buffer;
  }
  const f32 = (s) => new Float32Array(bytes(s));
  const f64 = (s) => new Float64Array(bytes(s));
  const N = D.frames, t = f64(D.t);
  const joints = D.joints.map((j) => ({ name: j.name, ground: j.ground, x: f32(j.x), y: f32(j.y) }));
  const bodies = D.bodies.map((b) => ({ name: b.name, from: b.from, to: b.to, shapes: b.shapes, modal: b.modal.map(f32) }));
  // One inset per clearance joint (joint.*'s first), each with its canvas, note and orbit.
  const insets = D.clearances.map((c) => ({ name: c.name, model: c.model, c: c.clearance,
    x: f32(c.x), y: f32(c.y), force: c.force ? f32(c.force) : null, orbit: null, canvas: null, note: null }));
  // A body's label: halfway along its drawn outline (px), 10 px off it on the upper
  // side, so that the labels of bodies meeting at a joint do not sit on that joint (a white
  // halo keeps a label legible where another body passes under it).
  const labelPoint = (pts) => {
    const lengths = pts.slice(1).map((p, n) => Math.hypot(p[0] - pts[n][0], p[1] - pts[n][1]));
    let rest = lengths.reduce((a, l) => a + l, 0) / 2;
    for (let n = 0; n < lengths.length; n++) {
      if (rest <= lengths[n] && lengths[n] > 0) {
        const [a, b] = [pts[n], pts[n + 1]];
        const u = [(b[0] - a[0]) / lengths[n], (b[1] - a[1]) / lengths[n]];
        const normal = u[0] >= 0 ? [u[1], -u[0]] : [-u[1], u[0]];
        return [a[0] + u[0] * rest + 10 * normal[0] - 4, a[1] + u[1] * rest + 10 * normal[1] + 4];
      }
      rest -= lengths[n];
    }
    return [pts[0][0] + 8, pts[0][1] - 8];
  };
  const plots = D.plots.map((p) => ({ name: p.name, unit: p.unit, low: f32(p.low), high: f32(p.high) }));
  const COLORS = ["#1565c0", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00"];
  const state = { frame: 0, playing: false, speed: 0.1, mag: D.magnification, simTime: t[0], last: null, drawn: [] };
  const $ = (id) => document.getElementById(id);
  $("title").textContent = D.title;
  document.title = "linkdyn view: " + D.title;

  // Bounds of every joint over the run, with room for the deflection.
  let xmin = Infinity, xmax = -Infinity, ymin = Infinity, ymax = -Infinity;
  for (const j of joints) for (let k = 0; k < N; k++) {
    xmin = Math.min(xmin, j.x[k]); xmax = Math.max(xmax, j.x[k]);
    ymin = Math.min(ymin, j.y[k]); ymax = Math.max(ymax, j.y[k]);
  }
  const span = Math.max(xmax - xmin, ymax - ymin, 1e-9), pad = 0.12 * span;
  xmin -= pad; xmax += pad; ymin -= pad; ymax += pad;

  function fit(canvas) {
    const r = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(r.width * dpr));
    canvas.height = Math.max(1, Math.round(r.height * dpr));
    const g = canvas.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { g, w: r.width, h: r.height };
  }
  // World (m, y up) to canvas pixels, equal scales.
  function transform(w, h) {
    const s = Math.min(w / (xmax - xmin), h / (ymax - ymin));
    const ox = (w - s * (xmax - xmin)) / 2, oy = (h - s * (ymax - ymin)) / 2;
    return { s, px: (x) => ox + s * (x - xmin), py: (y) => h - oy - s * (y - ymin) };
  }

  function bodyPoints(b, k, mag) {
    const a = joints[b.from], e = joints[b.to];
    const x0 = a.x[k], y0 = a.y[k], dx = e.x[k] - x0, dy = e.y[k] - y0;
    const len = Math.hypot(dx, dy) || 1, nx = -dy / len, ny = dx / len;
    const nodes = b.shapes.length ? b.shapes[0].length : 2, pts = [];
    for (let n = 0; n < nodes; n++) {
      const xi = n / (nodes - 1);
      let w = 0;
      for (let i = 0; i < b.shapes.length; i++) w += b.shapes[i][n] * b.modal[i][k];
      pts.push([x0 + xi * dx + mag * w * nx, y0 + xi * dy + mag * w * ny, w]);
    }
    return pts;
  }

  const mech = $("mechanism");
  for (const clr of insets) {
    clr.canvas = document.createElement("canvas");
    clr.canvas.className = "inset"; clr.canvas.dataset.joint = clr.name;
    clr.note = document.createElement("div");
    clr.note.className = "note";
    $("inset-panel").append(clr.canvas, clr.note);
  }
  function drawMechanism() {
    const { g, w, h } = fit(mech), T = transform(w, h), k = state.frame;
    g.clearRect(0, 0, w, h);
    // Ground line between the fixed joints.
    const fixed = joints.filter((j) => j.ground);
    g.strokeStyle = "#999"; g.setLineDash([6, 4]); g.lineWidth = 1;
    g.beginPath();
    fixed.forEach((j, i) => (i ? g.lineTo : g.moveTo).call(g, T.px(j.x[k]), T.py(j.y[k])));
    g.stroke(); g.setLineDash([]);
    bodies.forEach((b, i) => {
      const pts = bodyPoints(b, k, state.mag);
      g.strokeStyle = COLORS[i % COLORS.length]; g.lineWidth = 5; g.lineCap = "round"; g.lineJoin = "round";
      g.beginPath();
      pts.forEach((p, n) => (n ? g.lineTo : g.moveTo).call(g, T.px(p[0]), T.py(p[1])));
      g.stroke();
      const at = labelPoint(pts.map((p) => [T.px(p[0]), T.py(p[1])]));
      g.font = "12px sans-serif"; g.strokeStyle = "#fff"; g.lineWidth = 3;
      g.strokeText(b.name, at[0], at[1]);
      g.fillStyle = COLORS[i % COLORS.length]; g.fillText(b.name, at[0], at[1]);
    });
    state.drawn = joints.map((j) => ({ name: j.name, x: j.x[k], y: j.y[k], px: T.px(j.x[k]), py: T.py(j.y[k]) }));
    for (const j of state.drawn) {
      const ground = joints.find((q) => q.name === j.name).ground;
      if (ground) {
        g.fillStyle = "#555";
        g.beginPath(); g.moveTo(j.px, j.py); g.lineTo(j.px - 10, j.py + 16); g.lineTo(j.px + 10, j.py + 16); g.closePath(); g.fill();
      }
      g.fillStyle = "#fff"; g.strokeStyle = "#222"; g.lineWidth = 2;
      g.beginPath(); g.arc(j.px, j.py, 5, 0, 2 * Math.PI); g.fill(); g.stroke();
      g.fillStyle = "#222"; g.font = "12px sans-serif"; g.fillText(j.name, j.px + 7, j.py + 14);
    }
    // Scale bar.
    const bar = Math.pow(10, Math.floor(Math.log10(span / 3)));
    g.strokeStyle = "#222"; g.lineWidth = 2; g.beginPath();
    g.moveTo(12, h - 14); g.lineTo(12 + bar * T.s, h - 14); g.stroke();
    g.fillStyle = "#222"; g.fillText((bar * 1000).toPrecision(3) + " mm", 16 + bar * T.s, h - 10);
    $("scale").textContent = bodies.some((b) => b.shapes.length)
      ? "Deflections drawn × " + state.mag.toPrecision(4) + " (the links bend along their chord's normal; positions to scale)."
      : "Rigid links; positions to scale.";
  }

  function drawInsets() {
    $("inset-panel").style.display = insets.length ? "" : "none";
    for (const clr of insets) drawInset(clr);
  }
  function drawInset(clr) {
    const { g, w, h } = fit(clr.canvas), k = state.frame;
    const R = 0.42 * Math.min(w, h), r = 0.6 * R, cx = w / 2, cy = h / 2, gap = R - r;
    g.clearRect(0, 0, w, h);
    g.strokeStyle = "#444"; g.lineWidth = 2;
    g.beginPath(); g.arc(cx, cy, R, 0, 2 * Math.PI); g.stroke();
    // Where the journal's centre touches the wall (|e| = c).
    g.strokeStyle = "#999"; g.lineWidth = 1; g.setLineDash([4, 4]);
    g.beginPath(); g.arc(cx, cy, gap, 0, 2 * Math.PI); g.stroke(); g.setLineDash([]);
    if (!clr.orbit) {
      const orbit = new Path2D();
      for (let i = 0; i < N; i++) (i ? orbit.lineTo : orbit.moveTo).call(orbit, cx + gap * clr.x[i], cy - gap * clr.y[i]);
      clr.orbit = orbit;
    }
    g.strokeStyle = "rgba(21,101,192,0.25)"; g.lineWidth = 1; g.stroke(clr.orbit);
    const jx = cx + gap * clr.x[k], jy = cy - gap * clr.y[k];
    g.fillStyle = "rgba(198,40,40,0.15)"; g.strokeStyle = "#c62828"; g.lineWidth = 2;
    g.beginPath(); g.arc(jx, jy, r, 0, 2 * Math.PI); g.fill(); g.stroke();
    g.fillStyle = "#c62828"; g.beginPath(); g.arc(jx, jy, 3, 0, 2 * Math.PI); g.fill();
    g.fillStyle = "#222"; g.font = "13px sans-serif"; g.fillText(clr.name, 6, 16);
    let note = "Joint " + clr.name + " (" + clr.model + "): the journal in the bearing, its offset magnified to the clearance c = " +
      (clr.c * 1e3).toPrecision(3) + " mm (|e|/c = " + Math.hypot(clr.x[k], clr.y[k]).toFixed(3) + "); the orbit behind.";
    if (clr.force && clr.force[k] > 0) {
      let fmax = 0;
      for (let i = 0; i < N; i++) fmax = Math.max(fmax, clr.force[i]);
      const m = Math.hypot(clr.x[k], clr.y[k]) || 1, len = 0.9 * R * clr.force[k] / fmax;
      const ux = -clr.x[k] / m, uy = -clr.y[k] / m;  // on the journal, towards the bearing's centre
      const ex = jx + len * ux, ey = jy - len * uy;
      g.strokeStyle = "#2e7d32"; g.fillStyle = "#2e7d32"; g.lineWidth = 3;
      g.beginPath(); g.moveTo(jx, jy); g.lineTo(ex, ey); g.stroke();
      const a = Math.atan2(-(uy), ux);
      g.beginPath(); g.moveTo(ex, ey);
      g.lineTo(ex - 10 * Math.cos(a - 0.4), ey - 10 * Math.sin(a - 0.4));
      g.lineTo(ex - 10 * Math.cos(a + 0.4), ey - 10 * Math.sin(a + 0.4)); g.closePath(); g.fill();
      note += " Contact force " + clr.force[k].toPrecision(4) + " N (arrow, on the journal).";
    } else if (clr.force) {
      note += " Free flight.";
    }
    clr.note.textContent = note;
  }

  const plotCanvases = [];
  function buildPlots() {
    const box = $("plots");
    plots.forEach((p, i) => {
      const c = document.createElement("canvas");
      c.className = "plot"; c.dataset.name = p.name; box.appendChild(c);
      c.addEventListener("click", (ev) => {
        const r = c.getBoundingClientRect(), x = ev.clientX - r.left, L = plotLayout(r.width);
        const time = t[0] + (x - L.left) / (L.right - L.left) * (t[N - 1] - t[0]);
        setFrame(frameAt(time));
      });
      plotCanvases.push({ canvas: c, plot: p, color: COLORS[i % COLORS.length], background: null });
    });
  }
  const plotLayout = (w) => ({ left: 64, right: w - 10 });
  function drawPlots() {
    for (const P of plotCanvases) {
      const { g, w, h } = fit(P.canvas), L = plotLayout(w), p = P.plot;
      let lo = Infinity, hi = -Infinity;
      for (let i = 0; i < N; i++) { lo = Math.min(lo, p.low[i]); hi = Math.max(hi, p.high[i]); }
      if (hi <= lo) { hi = lo + 1; }
      const X = (time) => L.left + (time - t[0]) / ((t[N - 1] - t[0]) || 1) * (L.right - L.left);
      const Y = (v) => 8 + (hi - v) / (hi - lo) * (h - 26);
      if (!P.background || P.background.width !== P.canvas.width) {
        const off = document.createElement("canvas");
        off.width = P.canvas.width; off.height = P.canvas.height;
        const o = off.getContext("2d"), dpr = window.devicePixelRatio || 1;
        o.setTransform(dpr, 0, 0, dpr, 0, 0);
        o.strokeStyle = P.color; o.lineWidth = 1; o.beginPath();
        // A zigzag through each frame's extremes: the curve where the bucket holds one
        // sample, its envelope where it holds many.
        for (let i = 0; i < N; i++) {
          const x = X(t[i]);
          (i ? o.lineTo : o.moveTo).call(o, x, Y(p.low[i]));
          if (p.high[i] !== p.low[i]) o.lineTo(x, Y(p.high[i]));
        }
        o.stroke();
        o.fillStyle = "#222"; o.font = "11px sans-serif";
        o.fillText(hi.toPrecision(4), 2, 14); o.fillText(lo.toPrecision(4), 2, h - 20);
        o.fillText(p.name + " (" + p.unit + ")", L.left + 4, 14);
        o.fillText(t[0].toFixed(3) + " s", L.left, h - 4);
        o.fillText(t[N - 1].toFixed(3) + " s", L.right - 50, h - 4);
        P.background = off;
      }
      g.clearRect(0, 0, w, h);
      g.save(); g.setTransform(1, 0, 0, 1, 0, 0); g.drawImage(P.background, 0, 0); g.restore();
      const x = X(t[state.frame]);
      g.strokeStyle = "#000"; g.lineWidth = 1; g.beginPath(); g.moveTo(x, 4); g.lineTo(x, h - 16); g.stroke();
      g.fillStyle = "#000"; g.font = "11px sans-serif";
      g.fillText(p.high[state.frame].toPrecision(5) + " " + p.unit, Math.min(x + 4, w - 90), 26);
    }
  }

  function frameAt(time) {
    let a = 0, b = N - 1;
    if (time <= t[0]) return 0;
    if (time >= t[b]) return b;
    while (b - a > 1) { const m = (a + b) >> 1; if (t[m] <= time) a = m; else b = m; }
    return a;
  }
  function draw() {
    drawMechanism(); drawInsets(); drawPlots();
    $("scrub").value = String(state.frame);
    $("time").textContent = "t = " + t[state.frame].toFixed(5) + " s, frame " + (state.frame + 1) + " / " + N;
  }
  function setFrame(k) {
    state.frame = Math.max(0, Math.min(N - 1, Math.round(k)));
    state.simTime = t[state.frame];
    draw();
  }
  function tick(now) {
    if (!state.playing) { state.last = null; return; }
    if (state.last !== null) {
      state.simTime += (now - state.last) / 1000 * state.speed;
      if (state.simTime > t[N - 1]) state.simTime = t[0];
      state.frame = frameAt(state.simTime);
      draw();
    }
    state.last = now;
    requestAnimationFrame(tick);
  }
  function play(on) {
    state.playing = on;
    $("play").textContent = on ? "❚❚" : "▶";
    if (on) requestAnimationFrame(tick);
  }

  for (const s of [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1]) {
    const o = document.createElement("option");
    o.value = String(s); o.textContent = s + "× real time"; if (s === state.speed) o.selected = true;
    $("speed").appendChild(o);
  }
  $("speed").addEventListener("change", (e) => { state.speed = parseFloat(e.target.value); });
  $("scrub").max = String(N - 1);
  $("scrub").addEventListener("input", (e) => { play(false); setFrame(parseInt(e.target.value, 10)); });
  $("play").addEventListener("click", () => play(!state.playing));
  $("back").addEventListener("click", () => { play(false); setFrame(state.frame - 1); });
  $("next").addEventListener("click", () => { play(false); setFrame(state.frame + 1); });
  $("mag").value = String(state.mag.toPrecision(4));
  $("mag").addEventListener("change", (e) => {
    const v = parseFloat(e.target.value);
    if (isFinite(v) && v >= 0) { state.mag = v; draw(); } else { e.target.value = String(state.mag); }
  });
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" && e.target.type === "number") return;
    const step = e.shiftKey ? 10 : 1;
    if (e.key === " ") { e.preventDefault(); play(!state.playing); }
    else if (e.key === "ArrowRight") { e.preventDefault(); play(false); setFrame(state.frame + step); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); play(false); setFrame(state.frame - step); }
  });
  window.addEventListener("resize", () => { for (const clr of insets) clr.orbit = null; draw(); });
  buildPlots();
  draw();

  window.linkdynViewer = {
    frames: N,
    setFrame,
    frame: () => state.frame,
    time: () => t[state.frame],
    magnification: () => state.mag,
    // The joints as last drawn: model coordinates (m) and canvas pixels.
    joints: () => state.drawn.map((j) => Object.assign({}, j)),
    // The body's drawn points (model coordinates, deflection magnified) at this frame.
    body: (name) => bodyPoints(bodies.find((b) => b.name === name), state.frame, state.mag),
    // Each clearance inset's joint and journal offset over c at this frame (as drawn).
    insets: () => insets.map((c) => ({ name: c.name, model: c.model, x: c.x[state.frame], y: c.y[state.frame] })),
    play,
    ready: true,
  };
})();
