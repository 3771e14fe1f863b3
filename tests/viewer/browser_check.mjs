// Drives Debian's Chromium (headless, through playwright-core) over a run's replay page and
// checks what a person would see. Usage:
//   node browser_check.mjs URL RUN_DIR [--offline] [--measure] [--screenshot FILE.png]
// URL is the served page (http://127.0.0.1:PORT/) or an exported file (file:///...html).
// Prints one line per check and a JSON line of measurements (with --measure the frame rate
// over 2 s of playing too: the README's figures); exits 1 when a check fails.

import { existsSync, readFileSync } from "node:fs";
import { join } from "node:path";

import { openPage } from "./headless_chromium.mjs";

const [url, runDir, ...flags] = process.argv.slice(2);
const offline = flags.includes("--offline");
const measure = flags.includes("--measure");
const screenshotAt = flags.indexOf("--screenshot");
const screenshot = screenshotAt >= 0 ? flags[screenshotAt + 1] : null;

// A JPEG's pixel size, from its start-of-frame segment (read here independently of the browser).
function jpegSize(bytes) {
  for (let i = 2; i + 9 < bytes.length; ) {
    const marker = bytes[i + 1];
    const length = bytes.readUInt16BE(i + 2);
    if (marker >= 0xc0 && marker <= 0xc3) return { height: bytes.readUInt16BE(i + 5), width: bytes.readUInt16BE(i + 7) };
    i += 2 + length;
  }
  return { width: 0, height: 0 };
}

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok" : "FAILED"}: ${what}`);
  if (!ok) failures += 1;
}

// The run's own files, to compare the page with.
function csv(name) {
  const lines = readFileSync(join(runDir, name), "utf8").split("\n").filter((l) => l.length > 0);
  const header = lines[0].split(",");
  return { header, rows: lines.slice(1) };
}
const series = csv("timeseries.csv");
const tColumn = series.header.indexOf("t");
const errorColumn = series.header.indexOf("tracking_error_xy");
const seriesRows = series.rows.map((row) => row.split(","));

const { browser, page, consoleErrors } = await openPage({ offline });
const requests = [];
page.on("request", (request) => requests.push(request.url()));

const loadStart = Date.now();
await page.goto(url);
await page.waitForFunction(() => document.body.dataset.ready === "true" && window.quadtrackViewer.frames > 2, null, { timeout: 30000 });
const loadMs = Date.now() - loadStart;

const tFirst = Number(seriesRows[0][tColumn]);
const tLast = Number(seriesRows[seriesRows.length - 1][tColumn]);
// n more frames drawn (a lost WebGL context draws none until the browser restores it).
const waitFrames = async (n) => {
  const start = await page.evaluate(() => window.quadtrackViewer.frames);
  const drawn = await page.waitForFunction((s) => window.quadtrackViewer.frames >= s, start + n, { timeout: 30000 })
    .then(() => true, () => false);
  if (!drawn) {
    const lost = await page.evaluate(() => window.quadtrackViewer.contextLost);
    console.log(`FAILED: no frame drawn in 30 s${lost ? ": the WebGL context was lost and not restored" : ""}`);
    await browser.close();
    process.exit(1);
  }
};

// The scene's pixels, kept in the page (`window.snapshots[name]`); returns how many differ
// from the background.
const snapshot = (name) => page.evaluate((key) => {
  const canvas = document.getElementById("scene");
  const copy = document.createElement("canvas");
  copy.width = canvas.width;
  copy.height = canvas.height;
  const context = copy.getContext("2d");
  context.drawImage(canvas, 0, 0);
  const data = context.getImageData(0, 0, copy.width, copy.height).data;
  window.snapshots = window.snapshots ?? {};
  window.snapshots[key] = data;
  let differing = 0;
  for (let i = 0; i < data.length; i += 4) {
    if (Math.abs(data[i] - 0xf4) + Math.abs(data[i + 1] - 0xf4) + Math.abs(data[i + 2] - 0xf4) > 24) ++differing;
  }
  return { differing, total: data.length / 4, lost: window.quadtrackViewer.contextLost };
}, name);
// The snapshot of a drawn frame: taken again (up to 3 times) when the context was lost meanwhile.
const drawnSnapshot = async (name) => {
  for (let attempt = 0; ; ++attempt) {
    await waitFrames(2);
    const taken = await snapshot(name);
    if (!taken.lost || attempt == 2) return taken;
  }
};
// Pixels that differ between two snapshots, within `radius` px of (x, y) (CSS px).
const changedNear = (a, b, x, y, radius) => page.evaluate(([ka, kb, cx, cy, r]) => {
  const canvas = document.getElementById("scene");
  const scale = canvas.width / canvas.clientWidth;
  const [da, db] = [window.snapshots[ka], window.snapshots[kb]];
  let changed = 0;
  for (let py = Math.max(0, Math.floor((cy - r) * scale)); py < Math.min(canvas.height, (cy + r) * scale); ++py) {
    for (let px = Math.max(0, Math.floor((cx - r) * scale)); px < Math.min(canvas.width, (cx + r) * scale); ++px) {
      const i = 4 * (py * canvas.width + px);
      if (Math.abs(da[i] - db[i]) + Math.abs(da[i + 1] - db[i + 1]) + Math.abs(da[i + 2] - db[i + 2]) > 24) ++changed;
    }
  }
  return changed;
}, [a, b, x, y, radius]);

// The scene is drawn (not the background alone), and the UAV's marker moves on the screen
// between two slider positions: the pixels where it was and where it is change.
await page.evaluate((t) => window.quadtrackViewer.setTime(t), tFirst);
const pixels = await drawnSnapshot("early");
check(pixels.differing > 0.01 * pixels.total, `the scene is drawn (${pixels.differing} of ${pixels.total} pixels differ from the background)`);
const early = await page.evaluate(() => window.quadtrackViewer.uavOnScreen());
const tLate = tFirst + 0.8 * (tLast - tFirst);
await page.evaluate((t) => window.quadtrackViewer.setTime(t), tLate);
await drawnSnapshot("late");
const late = await page.evaluate(() => window.quadtrackViewer.uavOnScreen());
const moved = Math.hypot(late.x - early.x, late.y - early.y);
const leftBehind = await changedNear("early", "late", early.x, early.y, 12);
const arrived = await changedNear("early", "late", late.x, late.y, 12);
check(moved > 30 && leftBehind > 20 && arrived > 20,
      `the UAV moves on the screen between t=${tFirst} and t=${tLate.toFixed(2)}: ${moved.toFixed(1)} px, ` +
      `${leftBehind} pixels changed where it was and ${arrived} where it is`);

// A lost WebGL context (a GPU process reset) is survived: once the browser restores it, the
// scene is drawn again.
await page.evaluate(async () => {
  const context = document.getElementById("scene").getContext("webgl2");
  const lose = context.getExtension("WEBGL_lose_context");
  lose.loseContext();
  await new Promise((resolve) => setTimeout(resolve, 200));
  lose.restoreContext();
});
const restored = await drawnSnapshot("restored");
check(!restored.lost && restored.differing > 0.01 * restored.total,
      `the scene is drawn again after a lost WebGL context (${restored.differing} of ${restored.total} pixels differ from the background)`);

// The plot's cursor value is timeseries.csv's value at the cursor's time.
let worst = 0;
for (const fraction of [0.1, 0.37, 0.64, 0.9]) {
  const k = Math.floor(fraction * (seriesRows.length - 1));
  const t = Number(seriesRows[k][tColumn]);
  await page.evaluate((time) => window.quadtrackViewer.setTime(time), t);
  const values = await page.evaluate(() => window.quadtrackViewer.cursorValues());
  worst = Math.max(worst, Math.abs(values.tracking_error_xy - Number(seriesRows[k][errorColumn])));
}
check(worst === 0, `the tracking-error cursor shows timeseries.csv's value at 4 times (largest difference ${worst})`);

// The event list is events.csv.
const shown = await page.evaluate(() => window.quadtrackViewer.events());
const events = readFileSync(join(runDir, "events.csv"), "utf8").split("\n").slice(1).filter((l) => l.length > 0);
check(shown.length === events.length, `the event list has events.csv's ${events.length} events (shown ${shown.length})`);
const kinds = events.map((line) => line.split(",")[1]);
check(shown.every((row, k) => row[1] === kinds[k] && Number(row[0]) === Number(events[k].split(",")[0])),
      "each event's time and kind as in events.csv");

// The tag camera's image, when the run recorded them (images.csv): the last one at or before
// the slider's time, decoded at the file's size.
if (existsSync(join(runDir, "images.csv"))) {
  const imageRows = csv("images.csv").rows.map((row) => row.split(","));
  const imageTimes = imageRows.map((row) => Number(row[0]));
  let wrong = [];
  for (const fraction of [0.05, 0.5, 0.95]) {
    const t = tFirst + fraction * (tLast - tFirst);
    let expected = -1;
    imageTimes.forEach((time, k) => { if (time <= t) expected = k; });
    await page.evaluate((time) => window.quadtrackViewer.setTime(time), t);
    await page.waitForFunction(() => window.quadtrackViewer.cameraImage().complete);
    const shown = await page.evaluate(() => window.quadtrackViewer.cameraImage());
    const size = expected < 0 ? { width: 0, height: 0 } : jpegSize(readFileSync(join(runDir, "images", imageRows[expected][1])));
    if (shown.index !== expected || shown.width !== size.width || shown.height !== size.height) {
      wrong.push(`t=${t.toFixed(2)}: shown ${JSON.stringify(shown)}, expected image ${expected} of ${size.width}x${size.height}`);
    }
  }
  check(wrong.length === 0, `the tag camera's image at 3 times is images.csv's last before them${wrong.length ? ": " + wrong.join("; ") : ""}`);
}

// Playing moves time forward.
await page.evaluate((t) => window.quadtrackViewer.setTime(t), tFirst);
// A frame advances the time by at most 0.1 s times the speed (main.js), so a loaded machine's
// few frames take longer to get there: wait for it (up to 20 s) rather than a fixed time.
const playStart = Date.now();
await page.evaluate(() => window.quadtrackViewer.play(2));
const advanced = await page.waitForFunction((t) => window.quadtrackViewer.time > t + 0.3, tFirst, { timeout: 20000 })
  .then(() => true, () => false);
const played = await page.evaluate(() => window.quadtrackViewer.time);
check(advanced, `play advances the time (${(played - tFirst).toFixed(2)} s in ${Date.now() - playStart} ms at 2x)`);

// Frame rate while playing.
const fps = !measure ? null : await page.evaluate(() => new Promise((resolve) => {
  const start = performance.now();
  const startFrames = window.quadtrackViewer.frames;
  setTimeout(() => resolve((1000 * (window.quadtrackViewer.frames - startFrames)) / (performance.now() - start)), 2000);
}));

check(consoleErrors.length === 0, `no console error${consoleErrors.length ? ": " + consoleErrors.join(" | ") : ""}`);
const remote = requests.filter((r) => !r.startsWith(url) && !r.startsWith("data:") && !r.startsWith("blob:"));
check(remote.length === 0, `no request but the page's own${remote.length ? ": " + remote.join(" ") : ""}`);
if (screenshot) {
  await page.evaluate((t) => { window.quadtrackViewer.setTime(t); }, tFirst + 0.5 * (tLast - tFirst));
  await waitFrames(3);
  await page.screenshot({ path: screenshot });
}
const losses = await page.evaluate(() => window.quadtrackViewer.contextLosses);
if (losses > 1) console.log(`note: the WebGL context was lost ${losses - 1} times besides the check's, and restored`);
const frameTimes = await page.evaluate(() => window.quadtrackViewer.frameTimes());
console.log(JSON.stringify({ load_ms: loadMs, fps, frame: frameTimes, moved_px: moved, failures }));
await browser.close();
process.exit(failures === 0 ? 0 : 1);
