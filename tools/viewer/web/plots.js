// SPDX-License-Identifier: MIT
// Scalar plots beside the 3D view (solve times, tracking errors, clearance), with a cursor at the shown time.

/// The plots of a list of frames: [{title, series: [{label, color, dots, points: [[t, v]]}]}].
export function PlotsOf(frames) {
  const line = (label, color, key, scale = 1) => ({
    label, color, dots: false,
    points: frames.filter((f) => f[key] !== null && f[key] !== undefined).map((f) => [f.t, f[key] * scale]),
  });
  const events = (label, color, key) => ({
    label, color, dots: true,
    points: frames.flatMap((f) => f[key].filter((e) => e[1] !== null).map((e) => [e[0], e[1]])),
  });
  return [
    { title: 'MPC solve [ms]', series: [events('MPC', '#7b3fb0', 'mpc')] },
    { title: 'planner solve [µs]', series: [events('planner', '#2f6fd0', 'planner')] },
    { title: 'tick / WBC [µs] (max per frame)',
      series: [line('tick', '#555', 'tick_us'), line('WBC', '#d0452f', 'wbc_us')] },
    { title: 'tracking error [cm]', series: [line('CoM−ref (xy)', '#1e9e3e', 'com_error', 100),
      line('estimator', '#a06000', 'est_error', 100)] },
    { title: 'clearance [m]', series: [line('robot–obstacle', '#e8902a', 'clearance'),
      line('planner', '#2f6fd0', 'planner_clearance')] },
  ].filter((p) => p.series.some((s) => s.points.length > 0));
}

/// One plot on a canvas; Draw() caches the curves, Cursor() redraws only the cursor on top.
export class Plot {
  constructor(canvas, plot, t0, t1, onSeek) {
    this.canvas = canvas;
    this.plot = plot;
    this.t0 = t0;
    this.t1 = t1;
    this.cache = null;
    canvas.addEventListener('click', (e) => {
      const r = canvas.getBoundingClientRect();
      onSeek(this.t0 + (e.clientX - r.left - this.pad) / (r.width - this.pad - 4) * (this.t1 - this.t0));
    });
    this.pad = 34;
  }

  SetRange(t0, t1) { this.t0 = t0; this.t1 = t1; this.cache = null; }

  SetPlot(plot) { this.plot = plot; this.cache = null; }

  Draw() {
    const c = this.canvas, ctx = c.getContext('2d');
    const w = c.width, h = c.height, pad = this.pad, top = 14, bottom = h - 12;
    ctx.clearRect(0, 0, w, h);
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, w, h);
    const pts = this.plot.series.flatMap((s) => s.points.filter((p) => p[0] >= this.t0 && p[0] <= this.t1));
    // The axis spans [min(0, lowest), highest]; a few outliers (wall-clock spikes of a loaded machine) far above
    // the 99th percentile are drawn clipped at the top, so they do not flatten the rest.
    const values = pts.map((p) => p[1]).sort((a, b) => a - b);
    let lo = Math.min(0, values.length ? values[0] : 0), hi = values.length ? values[values.length - 1] : 1;
    const p99 = values.length ? values[Math.floor(0.99 * (values.length - 1))] : hi;
    const clipped = hi > 3 * p99 && p99 > lo;
    if (clipped) hi = 1.5 * p99;
    hi = Math.max(hi + (hi - lo) * 0.05, lo + 1e-9);
    this.x = (t) => pad + (t - this.t0) / Math.max(1e-9, this.t1 - this.t0) * (w - pad - 4);
    const y = (v) => bottom - (Math.min(v, hi) - lo) / (hi - lo) * (bottom - top);
    ctx.strokeStyle = '#ccc';
    ctx.strokeRect(pad, top, w - pad - 4, bottom - top);
    ctx.fillStyle = '#333';
    ctx.font = '10px sans-serif';
    ctx.fillText(this.plot.title + (clipped ? ' (clipped)' : ''), pad, 10);
    ctx.fillText(hi.toPrecision(3), 2, top + 8);
    ctx.fillText(lo.toPrecision(2), 2, bottom);
    let lx = w - 4;
    for (const s of [...this.plot.series].reverse()) {
      lx -= ctx.measureText(s.label).width + 4;
      ctx.fillStyle = s.color;
      ctx.fillText(s.label, lx, 10);
    }
    for (const s of this.plot.series) {
      ctx.strokeStyle = ctx.fillStyle = s.color;
      ctx.beginPath();
      let first = true;
      for (const p of s.points) {
        if (p[0] < this.t0 || p[0] > this.t1) continue;
        if (s.dots) ctx.fillRect(this.x(p[0]) - 1, y(p[1]) - 1, 2, 2);
        else if (first) { ctx.moveTo(this.x(p[0]), y(p[1])); first = false; } else ctx.lineTo(this.x(p[0]), y(p[1]));
      }
      if (!s.dots) ctx.stroke();
    }
    this.cache = ctx.getImageData(0, 0, w, h);
  }

  Cursor(t) {
    if (!this.cache) this.Draw();
    const ctx = this.canvas.getContext('2d');
    ctx.putImageData(this.cache, 0, 0);
    ctx.strokeStyle = '#000';
    ctx.beginPath();
    ctx.moveTo(this.x(t) + 0.5, 12);
    ctx.lineTo(this.x(t) + 0.5, this.canvas.height - 12);
    ctx.stroke();
  }
}
