// A time plot on a 2D canvas: series over the run's times, horizontal limit lines, bands
// where the target was not visible, and a cursor that follows the slider. Drawn from typed
// arrays (a 10-minute run at 100 Hz is 60 000 samples), decimated to the canvas's width.

import { indexAt } from "./run_data.js";

export class Plot {
  /** canvas; title; times (Float64Array, s); series [{name, values, color}]; limits
   *  [{value, label}]; visible (Float64Array of 0/1, or null). */
  constructor(canvas, title, times, series, limits, visible) {
    this.canvas = canvas;
    this.title = title;
    this.times = times;
    this.series = series;
    this.limits = limits;
    this.invisibleSpans = Plot.spansOf(times, visible);
    this.cursor = times[0];
    this.dirty = true;
    this.onSeek = null;
    // A loop, not Math.max(...values): a long run's samples exceed V8's argument limit.
    let yMax = 1e-9;
    for (const s of series) for (const v of s.values) if (v > yMax) yMax = v;
    for (const limit of limits) yMax = Math.max(yMax, limit.value);
    this.yMax = yMax * 1.1;
    canvas.addEventListener("click", (event) => {
      const rect = canvas.getBoundingClientRect();
      if (this.onSeek) this.onSeek(this.timeAtX(event.clientX - rect.left));
    });
    this.resize();
  }

  resize() {
    const ratio = window.devicePixelRatio;
    this.canvas.width = Math.max(1, Math.floor(this.canvas.clientWidth * ratio));
    this.canvas.height = Math.max(1, Math.floor(this.canvas.clientHeight * ratio));
    this.envelopes = this.series.map((s) => this.envelopeOf(s.values));
    this.dirty = true;
  }

  // Per pixel column of the plot's width: the time of its first sample and the least and
  // greatest value in it (NaN where it has none), computed once per size, not per frame.
  envelopeOf(values) {
    const columns = Math.max(1, Math.floor(this.canvas.clientWidth - this.margin.left - this.margin.right));
    const n = this.times.length;
    const envelope = { t: new Float64Array(columns), low: new Float64Array(columns), high: new Float64Array(columns) };
    for (let c = 0; c < columns; ++c) {
      const begin = Math.floor((c * n) / columns);
      const end = Math.max(begin + 1, Math.floor(((c + 1) * n) / columns));
      let low = Infinity;
      let high = -Infinity;
      for (let k = begin; k < end && k < n; ++k) {
        const v = values[k];
        if (!Number.isFinite(v)) continue;
        low = Math.min(low, v);
        high = Math.max(high, v);
      }
      envelope.t[c] = this.times[Math.min(begin, n - 1)];
      envelope.low[c] = low === Infinity ? NaN : low;
      envelope.high[c] = high === -Infinity ? NaN : high;
    }
    return envelope;
  }

  get margin() { return { left: 44, right: 8, top: 16, bottom: 16 }; }
  xOf(t) {
    const m = this.margin;
    const t0 = this.times[0];
    const t1 = this.times[this.times.length - 1];
    return m.left + ((t - t0) / Math.max(t1 - t0, 1e-9)) * (this.canvas.clientWidth - m.left - m.right);
  }
  timeAtX(x) {
    const m = this.margin;
    const t0 = this.times[0];
    const t1 = this.times[this.times.length - 1];
    return t0 + ((x - m.left) / (this.canvas.clientWidth - m.left - m.right)) * (t1 - t0);
  }
  yOf(value) {
    const m = this.margin;
    return m.top + (1 - value / this.yMax) * (this.canvas.clientHeight - m.top - m.bottom);
  }

  setCursor(t) {
    if (t !== this.cursor) this.dirty = true;
    this.cursor = t;
  }

  /** The series' values at the cursor (the sample at or before it), by name. */
  cursorValues() {
    const k = indexAt(this.times, this.cursor);
    return Object.fromEntries(this.series.map((s) => [s.name, s.values[k]]));
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    const context = this.canvas.getContext("2d");
    const ratio = window.devicePixelRatio;
    context.setTransform(ratio, 0, 0, ratio, 0, 0);
    const width = this.canvas.clientWidth;
    const height = this.canvas.clientHeight;
    context.clearRect(0, 0, width, height);
    this.drawInvisibleBands(context, height);
    context.font = "11px sans-serif";
    context.fillStyle = "#333";
    context.fillText(this.title, this.margin.left, 11);
    context.fillText(this.yMax.toPrecision(2), 2, this.margin.top + 8);
    context.fillText("0", 2, height - this.margin.bottom);
    for (const limit of this.limits) {
      context.strokeStyle = "#999";
      context.setLineDash([4, 3]);
      context.beginPath();
      context.moveTo(this.margin.left, this.yOf(limit.value));
      context.lineTo(width - this.margin.right, this.yOf(limit.value));
      context.stroke();
      context.setLineDash([]);
    }
    this.series.forEach((s, i) => this.drawSeries(context, s, this.envelopes[i]));
    const x = this.xOf(this.cursor);
    context.strokeStyle = "#000";
    context.beginPath();
    context.moveTo(x, this.margin.top);
    context.lineTo(x, height - this.margin.bottom);
    context.stroke();
    const values = this.cursorValues();
    context.fillText(Object.values(values).map((v) => (Number.isFinite(v) ? v.toFixed(3) : "-")).join(" "), x + 4, this.margin.top + 10);
  }

  // Two vertices per pixel column (its least and greatest value), so drawing costs the
  // width, not the run.
  drawSeries(context, s, envelope) {
    context.strokeStyle = s.color;
    context.beginPath();
    let started = false;
    for (let c = 0; c < envelope.t.length; ++c) {
      if (Number.isNaN(envelope.low[c])) continue;
      const x = this.xOf(envelope.t[c]);
      if (!started) context.moveTo(x, this.yOf(envelope.high[c]));
      else context.lineTo(x, this.yOf(envelope.high[c]));
      context.lineTo(x, this.yOf(envelope.low[c]));
      started = true;
    }
    context.stroke();
  }

  drawInvisibleBands(context, height) {
    context.fillStyle = "rgba(214, 39, 40, 0.10)";
    for (const [from, to] of this.invisibleSpans) {
      const x0 = this.xOf(from);
      context.fillRect(x0, this.margin.top, Math.max(1, this.xOf(to) - x0), height - this.margin.top - this.margin.bottom);
    }
  }

  // [from, to] times of the runs of samples where `visible` is 0.
  static spansOf(times, visible) {
    const spans = [];
    if (!visible) return spans;
    let from = null;
    for (let k = 0; k <= times.length; ++k) {
      const hidden = k < times.length && visible[k] === 0;
      if (hidden && from === null) from = times[k];
      if (!hidden && from !== null) {
        spans.push([from, times[Math.min(k, times.length - 1)]]);
        from = null;
      }
    }
    return spans;
  }
}
