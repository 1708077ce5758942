// Browser test of `linkdyn view`: opens the page of a run of each joint model in headless
// Chromium from the file system and checks that it loads without console errors or any
// network request, that the joints it draws at a given frame are where the run puts them
// (from timeseries.csv and the scenario of summary.json, computed here), that the
// controls work (keyboard, scrubber, a click on a plot), and saves a screenshot per model
// under target/browser-test/. A missing browser is a failure, never a skip.
//
//   node tests/browser/view.mjs LINKDYN_BIN OUT_DIR
//
// Needs playwright-core (npm) and Debian's chromium at /usr/bin/chromium (.ci/run
// installs both).

import { execFileSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const [bin, outDir] = process.argv.slice(2);
if (!bin || !outDir) {
  console.error("usage: node tests/browser/view.mjs LINKDYN_BIN OUT_DIR");
  process.exit(2);
}
const require = createRequire(path.resolve(outDir, "package.json"));
const { chromium } = require("playwright-core");
const CHROMIUM = process.env.CHROMIUM || "/usr/bin/chromium";

let failures = 0;
function check(ok, what) {
  if (!ok) {
    failures++;
    console.error("FAIL " + what);
  }
}

function readCsv(file) {
  const lines = fs.readFileSync(file, "utf8").trim().split("\n");
  const names = lines[0].split(",");
  const cols = Object.fromEntries(names.map((n) => [n, []]));
  for (const line of lines.slice(1)) line.split(",").forEach((v, i) => cols[names[i]].push(Number(v)));
  return cols;
}

// Where the run puts the joints at sample k: O2 = 0, O4 = L1 e(θ1), A = L2 e(θ2), the
// coupler's bearing A' = A + ε, C = O4 + L4 e(θ4) (the rocker's side: the page draws C
// from the coupler's).
function expectedJoints(cols, scenario, k) {
  const L1 = scenario.mechanism.ground_length, th1 = scenario.mechanism.ground_angle;
  const L2 = scenario.links.crank.length, L4 = scenario.links.rocker.length;
  const A = [L2 * Math.cos(cols.theta2[k]), L2 * Math.sin(cols.theta2[k])];
  const O4 = [L1 * Math.cos(th1), L1 * Math.sin(th1)];
  const out = { O2: [0, 0], O4, A, C: [O4[0] + L4 * Math.cos(cols.theta4[k]), O4[1] + L4 * Math.sin(cols.theta4[k])] };
  const c = scenario.joint.clearance;
  if (scenario.joint.model === "contact") out["A'"] = [A[0] + cols.ex[k], A[1] + cols.ey[k]];
  if (scenario.joint.model === "clearance-link") out["A'"] = [A[0] + c * Math.cos(cols.alpha2[k]), A[1] + c * Math.sin(cols.alpha2[k])];
  return out;
}

const MODELS = {
  ideal: ["joint.model=ideal"],
  "clearance-link": ["joint.model=clearance-link"],
  contact: ["joint.model=contact", "links.coupler.flexural_rigidity=2.37e3"],
};

const browser = await chromium.launch({
  executablePath: CHROMIUM,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
const timings = [];
try {
  for (const [model, sets] of Object.entries(MODELS)) {
    const dir = path.resolve(outDir, "run-" + model);
    const args = ["run", "--quiet", "--view", "--out", dir];
    for (const s of sets) args.push("--set", s);
    execFileSync(bin, args, { stdio: ["ignore", "ignore", "pipe"] });
    const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
    const errors = [], requests = [];
    page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    page.on("pageerror", (e) => errors.push(String(e)));
    page.on("request", (r) => { if (!r.url().startsWith("file:")) requests.push(r.url()); });
    const file = path.join(dir, "view.html");
    const start = Date.now();
    await page.goto("file://" + file);
    await page.waitForFunction(() => window.linkdynViewer && window.linkdynViewer.ready);
    const loaded = Date.now() - start;
    timings.push(`${model}: ${(fs.statSync(file).size / 1e6).toFixed(2)} MB, loaded in ${loaded} ms`);

    const cols = readCsv(path.join(dir, "timeseries.csv"));
    const scenario = JSON.parse(fs.readFileSync(path.join(dir, "summary.json"), "utf8")).scenario;
    const frames = await page.evaluate(() => window.linkdynViewer.frames);
    check(frames === cols.t.length, `${model}: ${frames} frames for ${cols.t.length} samples (no decimation at 2 revolutions)`);
    for (const k of [0, 1234, Math.floor(frames * 0.97), frames - 1]) {
      const drawn = await page.evaluate((k) => { window.linkdynViewer.setFrame(k); return window.linkdynViewer.joints(); }, k);
      const want = expectedJoints(cols, scenario, k);
      check(drawn.length === Object.keys(want).length, `${model}: joints ${drawn.map((j) => j.name)}`);
      for (const j of drawn) {
        const w = want[j.name];
        const err = w ? Math.hypot(j.x - w[0], j.y - w[1]) : Infinity;
        // float32 positions: a few 1e-8 m on a 0.3 m mechanism.
        check(err < 1e-6, `${model} frame ${k}: joint ${j.name} drawn at (${j.x}, ${j.y}), run has ${w} (error ${err} m)`);
        // The canvas really has the joint's white disc there.
        const rgba = await page.evaluate(({ x, y }) => {
          const c = document.getElementById("mechanism"), d = window.devicePixelRatio || 1;
          return Array.from(c.getContext("2d").getImageData(Math.round(x * d), Math.round(y * d), 1, 1).data);
        }, { x: j.px, y: j.py });
        check(rgba[0] > 230 && rgba[1] > 230 && rgba[2] > 230 && rgba[3] > 230, `${model} frame ${k}: pixel at joint ${j.name} is ${rgba}`);
      }
    }
    // Keyboard: → steps a frame, ← back, space plays and pauses.
    await page.evaluate(() => window.linkdynViewer.setFrame(100));
    await page.keyboard.press("ArrowRight");
    check(await page.evaluate(() => window.linkdynViewer.frame()) === 101, `${model}: → steps a frame`);
    await page.keyboard.press("ArrowLeft");
    check(await page.evaluate(() => window.linkdynViewer.frame()) === 100, `${model}: ← steps back`);
    await page.keyboard.press("Space");
    await page.waitForTimeout(400);
    await page.keyboard.press("Space");
    const after = await page.evaluate(() => window.linkdynViewer.frame());
    check(after > 100, `${model}: space plays (frame ${after} after 0.4 s at 0.1×)`);
    // The scrubber and a click on the first plot move the animation.
    await page.locator("#scrub").fill(String(frames - 1));
    check(await page.evaluate(() => window.linkdynViewer.frame()) === frames - 1, `${model}: the scrubber sets the frame`);
    const plot = page.locator("canvas.plot").first();
    const box = await plot.boundingBox();
    await plot.click({ position: { x: 64 + (box.width - 74) / 2, y: box.height / 2 } });
    const mid = await page.evaluate(() => window.linkdynViewer.time());
    const half = cols.t[0] + (cols.t[cols.t.length - 1] - cols.t[0]) / 2;
    check(Math.abs(mid - half) < 0.01 * half, `${model}: a click mid-plot goes to t = ${mid}, expected about ${half}`);
    const plots = await page.evaluate(() => Array.from(document.querySelectorAll("canvas.plot")).map((c) => c.dataset.name));
    const want = model === "contact" ? ["current", "torque", "contact_force"] : ["current", "torque"];
    check(JSON.stringify(plots) === JSON.stringify(want), `${model}: plots ${plots}`);
    const inset = await page.evaluate(() => getComputedStyle(document.getElementById("inset-panel")).display);
    check((inset === "none") === (model === "ideal"), `${model}: inset shown = ${inset !== "none"}`);
    await page.evaluate(() => window.linkdynViewer.setFrame(Math.floor(window.linkdynViewer.frames * 0.97)));
    await page.screenshot({ path: path.resolve(outDir, `view-${model}.png`), fullPage: true });
    check(errors.length === 0, `${model}: console errors ${JSON.stringify(errors)}`);
    check(requests.length === 0, `${model}: network requests ${JSON.stringify(requests)}`);
    await page.close();
  }
  // A 100-revolution run: decimated to the frame budget, and still responsive.
  {
    const dir = path.resolve(outDir, "run-100-revolutions");
    execFileSync(bin, ["run", "--quiet", "--view", "--out", dir, "--set", "simulation.cycles=100"],
      { stdio: ["ignore", "ignore", "pipe"] });
    const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    const file = path.join(dir, "view.html");
    const start = Date.now();
    await page.goto("file://" + file);
    await page.waitForFunction(() => window.linkdynViewer && window.linkdynViewer.ready);
    const loaded = Date.now() - start;
    const { frames, perFrame } = await page.evaluate(() => {
      const v = window.linkdynViewer, t0 = performance.now();
      for (let i = 0; i < 50; i++) v.setFrame((i * 7919) % v.frames);
      return { frames: v.frames, perFrame: (performance.now() - t0) / 50 };
    });
    const size = fs.statSync(file).size;
    timings.push(`100 revolutions: ${(size / 1e6).toFixed(2)} MB, ${frames} frames, loaded in ${loaded} ms, ${perFrame.toFixed(1)} ms per frame drawn`);
    check(frames <= 20000, `100 revolutions: ${frames} frames (budget 20000)`);
    check(size < 5e6, `100 revolutions: the page is ${size} bytes`);
    check(loaded < 10000, `100 revolutions: loaded in ${loaded} ms`);
    check(perFrame < 50, `100 revolutions: ${perFrame} ms per frame (20 frames per second at least)`);
    check(errors.length === 0, `100 revolutions: errors ${JSON.stringify(errors)}`);
    await page.close();
  }
  // Clearance at two joints (examples/four-bar-two-clearances.toml): an inset each, A's
  // and C's journal offsets over their clearances as the run's columns give them.
  {
    const dir = path.resolve(outDir, "run-two-clearances");
    const example = new URL("../../examples/four-bar-two-clearances.toml", import.meta.url).pathname;
    execFileSync(bin, ["run", example, "--quiet", "--view", "--out", dir, "--set", "simulation.cycles=0.5"],
      { stdio: ["ignore", "ignore", "pipe"] });
    const page = await browser.newPage({ viewport: { width: 1280, height: 1200 } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    await page.goto("file://" + path.join(dir, "view.html"));
    await page.waitForFunction(() => window.linkdynViewer && window.linkdynViewer.ready);
    const cols = readCsv(path.join(dir, "timeseries.csv"));
    const scenario = JSON.parse(fs.readFileSync(path.join(dir, "summary.json"), "utf8")).scenario;
    const c = { A: scenario.joint.clearance, C: scenario.clearances.C.clearance };
    const ecc = { A: [cols.ex, cols.ey], C: [cols.C_ex, cols.C_ey] };
    const frames = await page.evaluate(() => window.linkdynViewer.frames);
    for (const k of [0, Math.floor(frames / 2), frames - 1]) {
      const insets = await page.evaluate((k) => { window.linkdynViewer.setFrame(k); return window.linkdynViewer.insets(); }, k);
      check(JSON.stringify(insets.map((i) => i.name)) === '["A","C"]', `two clearances: insets ${insets.map((i) => i.name)}`);
      for (const i of insets) {
        // The journal relative to the bearing, −ε/c, in float32.
        const want = [-ecc[i.name][0][k] / c[i.name], -ecc[i.name][1][k] / c[i.name]];
        const err = Math.hypot(i.x - want[0], i.y - want[1]);
        check(err < 1e-6, `two clearances frame ${k}: inset ${i.name} at (${i.x}, ${i.y}), run has (${want}) (error ${err})`);
      }
    }
    const canvases = await page.evaluate(() => Array.from(document.querySelectorAll("canvas.inset")).map((e) => e.dataset.joint));
    check(JSON.stringify(canvases) === '["A","C"]', `two clearances: inset canvases ${canvases}`);
    await page.screenshot({ path: path.resolve(outDir, "view-two-clearances.png"), fullPage: true });
    check(errors.length === 0, `two clearances: errors ${JSON.stringify(errors)}`);
    await page.close();
  }
} finally {
  await browser.close();
}
for (const t of timings) console.log(t);
if (failures) {
  console.error(`${failures} check(s) failed`);
  process.exit(1);
}
console.log("browser test of the viewer passed; screenshots in " + outDir);
