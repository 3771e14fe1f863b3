// A run folder's files (inlined into the page by `quadtrack view`) as typed arrays.

/** Columns of a CSV with a header line, numbers as Float64Array (empty fields NaN); text
 *  columns (`kind`, `detail`, `status`, ...) are kept as strings when `textColumns` names them. */
export function parseCsv(text, textColumns = []) {
  const [header, ...rows] = csvRows(text);
  const columns = {};
  header.forEach((name, c) => {
    if (textColumns.includes(name)) {
      columns[name] = rows.map((row) => row[c] ?? "");
      return;
    }
    const values = new Float64Array(rows.length);
    rows.forEach((row, r) => {
      values[r] = row[c] === undefined || row[c] === "" ? NaN : Number(row[c]);
    });
    columns[name] = values;
  });
  return { header, columns, length: rows.length };
}

// The rows of a CSV text as arrays of fields, with RFC 4180 quoting ("a ""b""", commas and
// line breaks inside quotes); empty lines are skipped.
function csvRows(text) {
  const rows = [];
  let row = [];
  let field = "";
  let quoted = false;
  const endRow = () => {
    row.push(field);
    if (row.length > 1 || row[0] !== "") rows.push(row);
    row = [];
    field = "";
  };
  for (let i = 0; i < text.length; ++i) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') {
        field += '"';
        ++i;
      } else if (c === '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c === '"') {
      quoted = true;
    } else if (c === ",") {
      row.push(field);
      field = "";
    } else if (c === "\n") {
      endRow();
    } else if (c !== "\r") {
      field += c;
    }
  }
  if (field !== "" || row.length > 0) endRow();
  return rows;
}

/** A TUM trajectory (t x y z qx qy qz qw) as one Float64Array per column. */
export function parseTum(text) {
  const rows = text.split("\n").filter((line) => line.length > 0 && !line.startsWith("#"));
  const names = ["t", "x", "y", "z", "qx", "qy", "qz", "qw"];
  const columns = Object.fromEntries(names.map((name) => [name, new Float64Array(rows.length)]));
  rows.forEach((row, r) => {
    row.trim().split(/\s+/).forEach((value, c) => {
      columns[names[c]][r] = Number(value);
    });
  });
  return { columns, length: rows.length };
}

/** Index of the last sample at or before t in the sorted `times` (0 before the first). */
export function indexAt(times, t) {
  let lo = 0;
  let hi = times.length - 1;
  if (hi < 0 || t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

/** The run: world, time series, events, replans (trajectories.jsonl) and the TUM poses. */
export function loadRun(files) {
  const require = (name) => {
    if (!(name in files)) throw new Error(`the run has no ${name}`);
    return files[name];
  };
  // The adopted replans (those the UAV flew; a failed or rejected one is recorded too),
  // each line parsed when first shown (a 10-minute run has 6000) and kept among the last
  // kParsedReplans. Its time (key "t", which no nested object of a line has) is read now.
  const kParsedReplans = 64;
  const replanLines = require("trajectories.jsonl")
    .split("\n")
    .filter((line) => line.length > 0 && line.includes('"adopted":true'));
  const replanTimes = Float64Array.from(replanLines, (line) => Number((/"t":(-?[0-9.eE+-]+)/.exec(line) ?? [])[1]));
  const parsed = new Map();
  const replanAt = (index) => {
    if (index < 0 || index >= replanLines.length) return null;
    if (!parsed.has(index)) {
      if (parsed.size >= kParsedReplans) parsed.delete(parsed.keys().next().value);
      parsed.set(index, JSON.parse(replanLines[index]));
    }
    return parsed.get(index);
  };
  return {
    world: JSON.parse(require("world.json")),
    summary: JSON.parse(require("summary.json")),
    series: parseCsv(require("timeseries.csv")),
    events: parseCsv(require("events.csv"), ["kind", "detail"]),
    replanAt,
    replanTimes,
    uavTruth: parseTum(require("uav_truth.tum")),
    uavEstimate: parseTum(require("uav_estimate.tum")),
  };
}

/** The Bézier segments of a replan (control points, durations from start_time) at time t:
 *  the position, or null outside the trajectory. */
export function bezierAt(replan, t) {
  let start = replan.start_time;
  for (const segment of replan.segments) {
    if (t <= start + segment.duration) {
      const s = Math.min(Math.max((t - start) / segment.duration, 0), 1);
      return deCasteljau(segment.control_points, s);
    }
    start += segment.duration;
  }
  return null;
}

function deCasteljau(points, s) {
  let layer = points.map((p) => [...p]);
  while (layer.length > 1) {
    const next = [];
    for (let i = 0; i + 1 < layer.length; ++i) {
      next.push(layer[i].map((v, axis) => v + s * (layer[i + 1][axis] - v)));
    }
    layer = next;
  }
  return layer[0];
}

/** The tag camera's JPEGs ([t, base64] pairs from images.csv) as times and data, or null when
 *  the run recorded none. */
export function loadImages(pairs) {
  if (!Array.isArray(pairs) || pairs.length === 0) return null;
  return { times: Float64Array.from(pairs, (image) => image[0]), data: pairs.map((image) => image[1]) };
}
