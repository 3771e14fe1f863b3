// The replay page of a quadtrack run: the 3D scene at the slider's time, the events, and
// plots of tracking error, speed and acceleration against their limits. The run's files
// come inlined in <script id="quadtrack-run" type="application/json"> (`quadtrack view`).

import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

import { bezierAt, indexAt, loadImages, loadRun } from "./run_data.js";
import { Plot } from "./plot.js";

const runFiles = JSON.parse(document.getElementById("quadtrack-run").textContent).files;
const run = loadRun(runFiles);
const times = run.series.columns.t;
const column = (name) => run.series.columns[name];
const tStart = times[0];
const tEnd = times[times.length - 1];

// --- The scene (world ENU, z up) ------------------------------------------------------
const canvas = document.getElementById("scene");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
// A lost WebGL context (the GPU process reset, e.g. by its watchdog on a loaded machine)
// blanks the canvas until the browser restores it; three.js then rebuilds its state. Frames
// are counted only when drawn.
let contextLosses = 0;
canvas.addEventListener("webglcontextlost", () => { ++contextLosses; });
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f4);
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 500);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, canvas);
scene.add(new THREE.AmbientLight(0xffffff, 0.7));
const sun = new THREE.DirectionalLight(0xffffff, 0.8);
sun.position.set(3, -4, 10);
scene.add(sun);

const vec = (a) => new THREE.Vector3(a[0], a[1], a[2]);
const boundsMin = vec(run.world.bounds.min);
const boundsMax = vec(run.world.bounds.max);
const floorZ = boundsMin.z;
const roomCentre = boundsMin.clone().add(boundsMax).multiplyScalar(0.5);
const roomSize = boundsMax.clone().sub(boundsMin);

function boxMesh(box, material) {
  const size = vec(box.max).sub(vec(box.min));
  const mesh = new THREE.Mesh(new THREE.BoxGeometry(size.x, size.y, size.z), material);
  mesh.position.copy(vec(box.min).add(vec(box.max)).multiplyScalar(0.5));
  return mesh;
}
// One unit box's edges, scaled and placed per box: a replan's corridor is redrawn at the
// replan rate, and new geometries each time would fill the GPU's memory.
const unitBoxEdges = new THREE.EdgesGeometry(new THREE.BoxGeometry(1, 1, 1));
function boxEdges(box, color) {
  const edges = new THREE.LineSegments(unitBoxEdges, new THREE.LineBasicMaterial({ color }));
  setBox(edges, box);
  return edges;
}
function setBox(object, box) {
  object.scale.copy(vec(box.max).sub(vec(box.min)));
  object.position.copy(vec(box.min).add(vec(box.max)).multiplyScalar(0.5));
}
function polyline(points, color) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  return new THREE.Line(geometry, new THREE.LineBasicMaterial({ color }));
}
// A line whose points change (at most `capacity`): one buffer, rewritten in place.
function dynamicLine(capacity, color, Kind = THREE.Line) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(3 * capacity), 3));
  geometry.setDrawRange(0, 0);
  const line = new Kind(geometry, new THREE.LineBasicMaterial({ color }));
  line.frustumCulled = false;
  line.setPoints = (points) => {
    const attribute = geometry.getAttribute("position");
    const n = Math.min(points.length, capacity);
    for (let i = 0; i < n; ++i) attribute.setXYZ(i, points[i].x, points[i].y, points[i].z);
    attribute.needsUpdate = true;
    geometry.setDrawRange(0, n);
  };
  return line;
}

scene.add(boxEdges(run.world.bounds, 0x888888));
const floor = new THREE.Mesh(new THREE.PlaneGeometry(roomSize.x, roomSize.y),
                             new THREE.MeshLambertMaterial({ color: 0xdddddd }));
floor.position.set(roomCentre.x, roomCentre.y, floorZ);
scene.add(floor);
const obstacleMaterial = new THREE.MeshLambertMaterial({ color: 0x8a6d4b, transparent: true, opacity: 0.75 });
for (const box of run.world.obstacles) scene.add(boxMesh(box, obstacleMaterial));

// Truth and estimate of the UAV over the whole run, and the target's truth, each drawn with
// at most kPathPoints points: a 10-minute run at 100 Hz has 60 000, which software GL
// (headless Chromium's) draws at 7 frames per second; 4000 keep a point every 15 cm at 1 m/s.
const kPathPoints = 4000;
function pathOf(n, pointAt) {
  const stride = Math.max(1, Math.ceil(n / kPathPoints));
  const points = [];
  for (let k = 0; k < n; k += stride) points.push(pointAt(k));
  if (n > 0 && (n - 1) % stride !== 0) points.push(pointAt(n - 1));
  return points;
}
const tumPath = (tum) => pathOf(tum.length, (k) => new THREE.Vector3(tum.columns.x[k], tum.columns.y[k], tum.columns.z[k]));
scene.add(polyline(tumPath(run.uavTruth), 0x1f77b4));
scene.add(polyline(tumPath(run.uavEstimate), 0xff7f0e));
const targetHeight = run.world.target.height;
scene.add(polyline(pathOf(times.length, (k) => new THREE.Vector3(column("target_x")[k], column("target_y")[k], floorZ + 0.01)), 0x2ca02c));

// The UAV: a body, four arms and a nose, oriented by the truth's attitude.
const uav = new THREE.Group();
const radius = run.world.uav.radius;
const armMaterial = new THREE.MeshLambertMaterial({ color: 0x222222 });
for (const angle of [Math.PI / 4, -Math.PI / 4]) {
  const arm = new THREE.Mesh(new THREE.BoxGeometry(2 * radius, 0.02, 0.02), armMaterial);
  arm.rotation.z = angle;
  uav.add(arm);
}
const nose = new THREE.Mesh(new THREE.ConeGeometry(0.04, 0.15, 12), new THREE.MeshLambertMaterial({ color: 0xd62728 }));
nose.rotation.z = -Math.PI / 2;
nose.position.x = 0.12;
uav.add(nose);
scene.add(uav);

// The tag camera's footprint on the floor: its image corners' rays at the current pose.
const footprint = dynamicLine(4, 0x9467bd, THREE.LineLoop);
scene.add(footprint);
const camInfo = run.world.tag_camera;
const T_body_cam = new THREE.Matrix4().set(...camInfo.T_body_cam.flat());

// The target: the UGV's body with its tag on top, at the truth's pose.
const target = new THREE.Group();
const ugv = new THREE.Mesh(new THREE.BoxGeometry(0.4, 0.3, Math.max(targetHeight - floorZ - 0.01, 0.05)),
                           new THREE.MeshLambertMaterial({ color: 0x2ca02c }));
ugv.position.z = -(Math.max(targetHeight - floorZ - 0.01, 0.05)) / 2;
target.add(ugv);
const tagSize = run.world.target.tag_size;
const tag = new THREE.Mesh(new THREE.PlaneGeometry(tagSize, tagSize), new THREE.MeshBasicMaterial({ color: 0x111111 }));
tag.position.z = 0.002;
target.add(tag);
scene.add(target);
const targetEstimate = new THREE.Mesh(new THREE.RingGeometry(0.12, 0.16, 24), new THREE.MeshBasicMaterial({ color: 0xff7f0e }));
scene.add(targetEstimate);

// The replan in force: its corridor, planned trajectory and predicted target path.
const corridorCubes = [];  // reused from replan to replan, hidden when not needed
const corridorMaterial = new THREE.LineBasicMaterial({ color: 0xe377c2 });
const plannedLine = dynamicLine(64, 0xe377c2);
const predictionLine = dynamicLine(512, 0x17becf);
scene.add(plannedLine, predictionLine);
let shownReplan = -1;

function showReplan(index) {
  if (index === shownReplan) return;
  shownReplan = index;
  const replan = run.replanAt(index);
  const cubes = replan ? replan.corridor : [];
  while (corridorCubes.length < cubes.length) {
    const cube = new THREE.LineSegments(unitBoxEdges, corridorMaterial);
    corridorCubes.push(cube);
    scene.add(cube);
  }
  corridorCubes.forEach((cube, i) => {
    cube.visible = i < cubes.length;
    if (cube.visible) setBox(cube, cubes[i]);
  });
  if (!replan) {
    plannedLine.setPoints([]);
    predictionLine.setPoints([]);
    return;
  }
  const duration = replan.segments.reduce((sum, segment) => sum + segment.duration, 0);
  const samples = [];
  for (let k = 0; k <= 60; ++k) {
    const p = bezierAt(replan, replan.start_time + (duration * k) / 60);
    if (p) samples.push(vec(p));
  }
  plannedLine.setPoints(samples);
  predictionLine.setPoints((replan.target_path ?? []).map((row) => new THREE.Vector3(row[1], row[2], row[3])));
}

function setFootprint(T_world_body) {
  const T_world_cam = T_world_body.clone().multiply(T_body_cam);
  const origin = new THREE.Vector3().setFromMatrixPosition(T_world_cam);
  const corners = [[0, 0], [camInfo.width, 0], [camInfo.width, camInfo.height], [0, camInfo.height]];
  const points = corners.map(([u, v]) => {
    const ray = new THREE.Vector3((u - camInfo.cx) / camInfo.fx, (v - camInfo.cy) / camInfo.fy, 1)
                    .transformDirection(T_world_cam);
    const s = ray.z < -1e-6 ? (floorZ - origin.z) / ray.z : 50;  // a ray above the horizon: far away
    return origin.clone().addScaledVector(ray, Math.min(s, 50));
  });
  footprint.setPoints(points);
}

// --- Time: slider, play/pause, speed, events ------------------------------------------
const slider = document.getElementById("time");
slider.min = tStart;
slider.max = tEnd;
slider.step = 0.01;
const timeLabel = document.getElementById("time-label");
const playButton = document.getElementById("play");
const speedSelect = document.getElementById("speed");
let now = tStart;
let playing = false;

const markers = document.getElementById("event-markers");
const eventList = document.getElementById("events");
const { t: eventTimes, kind: eventKinds, detail: eventDetails } = run.events.columns;
for (let k = 0; k < run.events.length; ++k) {
  const marker = document.createElement("div");
  marker.className = `marker kind-${eventKinds[k]}`;
  marker.style.left = `${(100 * (Math.max(eventTimes[k], tStart) - tStart)) / (tEnd - tStart)}%`;
  marker.title = `${eventTimes[k].toFixed(2)} s ${eventKinds[k]}`;
  markers.append(marker);
  const row = eventList.insertRow();
  row.insertCell().textContent = eventTimes[k].toFixed(3);
  row.insertCell().textContent = eventKinds[k];
  row.insertCell().textContent = eventDetails[k];
  row.addEventListener("click", () => setTime(eventTimes[k]));
}

// --- Plots -----------------------------------------------------------------------------
const vMax = run.world.uav.max_velocity;
const aMax = run.world.uav.max_acceleration;
const visible = column("target_visible");
const axisMax = (x, y, z) => Float64Array.from(times, (_, k) => Math.max(Math.abs(x[k]), Math.abs(y[k]), Math.abs(z[k])));
const plots = [
  new Plot(document.getElementById("plot-error"), "tracking error xy (m)", times,
           [{ name: "tracking_error_xy", values: column("tracking_error_xy"), color: "#1f77b4" }], [], visible),
  new Plot(document.getElementById("plot-speed"), "largest axis speed (m/s)", times,
           [{ name: "speed_axis", values: axisMax(column("uav_vx"), column("uav_vy"), column("uav_vz")), color: "#2ca02c" }],
           [{ value: vMax, label: "limit" }], visible),
  new Plot(document.getElementById("plot-acceleration"), "largest axis setpoint acceleration (m/s²)", times,
           [{ name: "acceleration_axis", values: axisMax(column("set_ax"), column("set_ay"), column("set_az")), color: "#d62728" }],
           [{ value: aMax, label: "limit" }], visible),
];
for (const plot of plots) plot.onSeek = (t) => setTime(t);

// --- Camera modes ----------------------------------------------------------------------
let follow = false;
function topView() {
  follow = false;
  controls.target.copy(roomCentre);
  camera.position.set(roomCentre.x, roomCentre.y - 0.01, roomCentre.z + Math.max(roomSize.x, roomSize.y) * 1.3);
  controls.update();
}
function orbitView() {
  follow = false;
  controls.target.copy(roomCentre);
  camera.position.set(roomCentre.x - roomSize.x * 0.2, roomCentre.y - roomSize.y * 1.2, roomCentre.z + roomSize.z * 2.0);
  controls.update();
}
document.getElementById("view-orbit").addEventListener("click", orbitView);
document.getElementById("view-top").addEventListener("click", topView);
document.getElementById("view-follow").addEventListener("click", () => { follow = true; });
orbitView();

// --- The tag camera's image (a run with --record-images) --------------------------------
const cameraPanel = document.getElementById("camera-panel");
const cameraImage = document.getElementById("camera");
const cameraCaption = document.getElementById("camera-caption");
// The tag camera's JPEGs, when the run recorded them (images.csv).
const cameraImages = loadImages(runFiles.images);
cameraPanel.hidden = !cameraImages;
let shownImage = -2;  // none yet shown: the first call shows an image or says there is none yet
// The last image at or before now; the <img> changes only when that does.
function showCameraImage() {
  if (!cameraImages) return;
  const imageTimes = cameraImages.times;
  const k = imageTimes.length && now >= imageTimes[0] ? indexAt(imageTimes, now) : -1;
  if (k === shownImage) return;
  shownImage = k;
  if (k < 0) {
    cameraImage.removeAttribute("src");
    cameraCaption.textContent = "tag camera: no image yet";
    return;
  }
  cameraImage.src = `data:image/jpeg;base64,${cameraImages.data[k]}`;
  cameraCaption.textContent = `tag camera at ${imageTimes[k].toFixed(2)} s`;
}

// The events at or before now are greyed; only the rows whose side changed are touched (a
// long run has thousands).
let pastEvents = 0;
function markPastEvents() {
  // How many events are at or before now (events.csv is in time order).
  const past = eventTimes.length && now >= eventTimes[0] ? indexAt(eventTimes, now) + 1 : 0;
  for (let k = Math.min(past, pastEvents); k < Math.max(past, pastEvents); ++k) {
    eventList.rows[k].classList.toggle("past", k < past);
  }
  pastEvents = past;
}

// --- State at a time -------------------------------------------------------------------
const truth = run.uavTruth.columns;
function setTime(t) {
  now = Math.min(Math.max(t, tStart), tEnd);
  slider.value = now;
  timeLabel.textContent = `${now.toFixed(2)} s`;
  const k = indexAt(truth.t, now);
  const position = new THREE.Vector3(truth.x[k], truth.y[k], truth.z[k]);
  const attitude = new THREE.Quaternion(truth.qx[k], truth.qy[k], truth.qz[k], truth.qw[k]);
  uav.position.copy(position);
  uav.quaternion.copy(attitude);
  setFootprint(new THREE.Matrix4().compose(position, attitude, new THREE.Vector3(1, 1, 1)));
  const s = indexAt(times, now);
  target.position.set(column("target_x")[s], column("target_y")[s], targetHeight);
  target.rotation.z = column("target_heading")[s];
  const estX = column("target_est_x")[s];
  targetEstimate.visible = Number.isFinite(estX);
  if (targetEstimate.visible) targetEstimate.position.set(estX, column("target_est_y")[s], floorZ + 0.02);
  // The plan in force: the last adopted one at or before now; none before the first.
  showReplan(run.replanTimes.length && now >= run.replanTimes[0] ? indexAt(run.replanTimes, now) : -1);
  for (const plot of plots) plot.setCursor(now);
  markPastEvents();
  showCameraImage();
  if (follow) {
    const offset = camera.position.clone().sub(controls.target);
    controls.target.copy(position);
    camera.position.copy(position).add(offset);
  }
}
slider.addEventListener("input", () => setTime(Number(slider.value)));
playButton.addEventListener("click", () => {
  playing = !playing;
  if (playing && now >= tEnd) setTime(tStart);
  playButton.textContent = playing ? "pause" : "play";
});

// --- Drawing ---------------------------------------------------------------------------
function resize() {
  const width = canvas.clientWidth;
  const height = canvas.clientHeight;
  if (canvas.width !== Math.floor(width * window.devicePixelRatio) || canvas.height !== Math.floor(height * window.devicePixelRatio)) {
    renderer.setSize(width, height, false);
    camera.aspect = width / Math.max(height, 1);
    camera.updateProjectionMatrix();
    for (const plot of plots) plot.resize();
  }
}
let frames = 0;
let frameTimes = {};
let last = performance.now();
function frame(wallNow) {
  const dt = Math.min((wallNow - last) / 1000, 0.1);
  last = wallNow;
  if (playing) {
    setTime(now + dt * Number(speedSelect.value));
    if (now >= tEnd) {
      playing = false;
      playButton.textContent = "play";
    }
  }
  const t0 = performance.now();
  resize();
  controls.update();
  renderer.render(scene, camera);
  const t1 = performance.now();
  for (const plot of plots) plot.draw();
  const t2 = performance.now();
  frameTimes = { total_ms: t2 - wallNow, scene_ms: t1 - t0, plots_ms: t2 - t1 };
  if (!renderer.getContext().isContextLost()) ++frames;
  requestAnimationFrame(frame);
}
setTime(tStart);
requestAnimationFrame(frame);

// What the tests (and a curious user's console) read of the page.
window.quadtrackViewer = {
  get time() { return now; },
  /** Frames drawn (none while the WebGL context is lost). */
  get frames() { return frames; },
  /** Whether the WebGL context is lost now, and how often it was. */
  get contextLost() { return renderer.getContext().isContextLost(); },
  get contextLosses() { return contextLosses; },
  get playing() { return playing; },
  setTime,
  play(speed = 1) { speedSelect.value = String(speed); if (!playing) playButton.click(); },
  /** The UAV's position on the canvas, px from its top left. */
  uavOnScreen() {
    const p = uav.position.clone().project(camera);
    return { x: ((p.x + 1) / 2) * canvas.clientWidth, y: ((1 - p.y) / 2) * canvas.clientHeight };
  },
  /** Each plot's value at the cursor, by series name. */
  cursorValues() { return Object.assign({}, ...plots.map((plot) => plot.cursorValues())); },
  /** The event list as shown: [t, kind, detail] rows. */
  events() { return Array.from(eventList.rows, (row) => Array.from(row.cells, (cell) => cell.textContent)); },
  replanShown() { return shownReplan; },
  /** The tag camera's image shown: its index in images.csv (-1: none), time and pixel size. */
  cameraImage() {
    return {
      index: shownImage,
      t: shownImage >= 0 ? cameraImages.times[shownImage] : null,
      complete: cameraImage.complete,
      width: cameraImage.naturalWidth,
      height: cameraImage.naturalHeight,
    };
  },
  /** The last frame's costs, ms: the scene's rendering, the plots', and all since its start. */
  frameTimes() { return frameTimes; },
};
document.body.dataset.ready = "true";
