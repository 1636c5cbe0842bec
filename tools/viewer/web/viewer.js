// SPDX-License-Identifier: MIT
// The viewer page: loads a replay (/api/replay), a campaign table (/api/campaign) or a live stream (/ws) and draws it.
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { StriderScene } from './scene.js';
import { PlotsOf, Plot } from './plots.js';
import { LinkHealth } from './link_health.js';

const $ = (id) => document.getElementById(id);
const LAYERS = [['robot', 'robot'], ['nominal', 'nominal steps'], ['planned', 'planned'], ['actual', 'actual'],
  ['com', 'CoM + ref'], ['forces', 'forces'], ['obstacles', 'obstacles'], ['prediction', 'prediction']];
const LIVE_BUFFER_S = 20;     // frames kept for the plots of a live stream
const VELOCITY_WINDOW_S = 0.1;  // obstacle velocity for the predicted path: backward difference over this
const MODE_NAMES = ['init', 'damping', 'stand', 'walk', 'stopping'];

// The page's state for the tests and for people poking at it from the console.
const api = window.strider = { ready: false, kind: null };

function ShowError(message) {
  const e = $('error');
  e.hidden = false;
  e.textContent = message;
  console.error(message);
}

async function GetJson(url) {
  const r = await fetch(url);
  const body = await r.json().catch(() => null);
  if (!r.ok) throw new Error(`${url}: ${(body && body.error) || r.statusText}`);
  return body;
}

function Fmt(v, digits = 3) { return v === null || v === undefined ? '–' : Number(v).toFixed(digits); }

/// The 3D view, its camera, the plots and the time line of one run (a replay, or a live stream's buffer).
class RunView {
  constructor(header, frames, live) {
    this.header = header;
    this.frames = frames;
    this.live = live;
    this.index = 0;
    this.playing = false;
    $('run-view').hidden = false;
    $('name').textContent = header.name + (live ? ' (live)' : '');
    this.view = new StriderScene($('three'));
    this.view.Build(header, live ? null : frames);
    this.controls = new OrbitControls(this.view.camera, $('three'));
    this.controls.addEventListener('change', () => this.Render());
    this.ShowNotes();
    this.BuildLayers();
    this.BuildTimeline();
    window.addEventListener('resize', () => this.Resize());
    this.Resize();
    this.BuildPlots();
    if (!live) this.ListEvents();
  }

  /// Mode changes and faults of a replay, each a link to its frame: the faults named by summary.json when it has
  /// them, else the changes of the logged fault mask.
  ListEvents() {
    const items = [];
    const named = (this.header.summary && this.header.summary.faults) || [];
    this.frames.forEach((f, i) => {
      const p = this.frames[i - 1];
      if (!p || f.mode !== p.mode) items.push([i, `mode ${MODE_NAMES[f.mode] || f.mode}`, '']);
      if (!named.length && p && f.faults !== p.faults && f.faults) {
        items.push([i, `faults 0x${f.faults.toString(16)}`, 'fault']);
      }
    });
    for (const x of named) {
      items.push([this.IndexAt(x.cycle / this.header.tick_rate_hz),
        `fault ${x.id} (index ${x.index}, value ${Fmt(x.value, 3)})`, 'fault']);
    }
    items.sort((a, b) => a[0] - b[0]);
    $('events').replaceChildren(...items.map(([i, text, cls]) => {
      const li = document.createElement('li');
      li.className = cls;
      li.textContent = `${this.frames[i].t.toFixed(3)} s  ${text}`;
      li.addEventListener('click', () => { this.Pause(); this.Show(i); });
      return li;
    }));
  }

  ShowNotes() {
    const s = this.header.shown;
    const notes = this.header.log_notes || [];  // a damaged flight log: what did not read
    $('shown-line').textContent = `legs: ${s.joints} · base: ${s.base} · ${this.header.frame_rate_hz} frames/s` +
      (notes.length ? ` · FLIGHT LOG DAMAGED: ${notes.join('; ')}` : '');
    $('shown').replaceChildren(...Object.entries(s).map(([k, v]) => {
      const li = document.createElement('li');
      li.textContent = `${k.replace('_', ' ')}: ${v}`;
      return li;
    }));
    $('summary').textContent = this.header.summary ? JSON.stringify(this.header.summary, null, 1) : '(no summary.json)';
  }

  BuildLayers() {
    $('layers').replaceChildren(...LAYERS.map(([key, label]) => {
      const l = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.checked = true;
      box.id = 'layer-' + key;
      box.addEventListener('change', () => { this.view.SetLayerVisible(key, box.checked); this.Render(); });
      l.append(box, ' ' + label);
      return l;
    }));
  }

  BuildTimeline() {
    const slider = $('slider');
    slider.addEventListener('input', () => { this.Pause(); this.Show(Number(slider.value)); });
    $('play').addEventListener('click', () => (this.playing ? this.Pause() : this.Play()));
    $('step-back').addEventListener('click', () => { this.Pause(); this.Show(this.index - 1); });
    $('step-fwd').addEventListener('click', () => { this.Pause(); this.Show(this.index + 1); });
    $('follow').addEventListener('change', () => this.Show(this.index));
    window.addEventListener('keydown', (e) => {
      if (e.target.tagName === 'INPUT' && e.target.type !== 'range') return;
      if (e.key === ' ') { e.preventDefault(); $('play').click(); }
      if (e.key === 'ArrowLeft' && e.target !== slider) $('step-back').click();
      if (e.key === 'ArrowRight' && e.target !== slider) $('step-fwd').click();
    });
    if (this.live) {
      for (const id of ['slider', 'step-back', 'step-fwd', 'speed']) $(id).disabled = true;
      $('play').textContent = '❚❚';
    }
  }

  BuildPlots() {
    const t0 = this.frames.length ? this.frames[0].t : 0;
    const t1 = this.frames.length ? this.frames[this.frames.length - 1].t : 1;
    const seek = (t) => { if (!this.live) { this.Pause(); this.Show(this.IndexAt(t)); } };
    this.plots = PlotsOf(this.frames).map((p) => {
      const c = document.createElement('canvas');
      c.width = 308;
      c.height = 92;
      $('plots').append(c);
      return new Plot(c, p, t0, t1, seek);
    });
  }

  /// Live: redraws the plots over the buffer (new series, new range).
  RefreshPlots() {
    if (!this.frames.length) return;
    const t1 = this.frames[this.frames.length - 1].t;
    const fresh = PlotsOf(this.frames);
    if (fresh.length !== this.plots.length) {
      $('plots').replaceChildren();
      this.BuildPlots();
    }
    const t0 = Math.max(this.frames[0].t, t1 - LIVE_BUFFER_S);
    fresh.forEach((p, i) => {
      this.plots[i].SetPlot(p);
      this.plots[i].SetRange(t0, t1);
    });
    this.plots.forEach((p) => p.Cursor(t1));
  }

  IndexAt(t) {
    let lo = 0, hi = this.frames.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (this.frames[mid].t <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  Velocities(i) {
    const f = this.frames[i];
    const j = this.IndexAt(f.t - VELOCITY_WINDOW_S);
    const g = this.frames[j];
    if (j === i || g.t >= f.t) return null;
    return f.obstacles.map((p, k) => (g.obstacles[k] ? p.map((v, a) => (v - g.obstacles[k][a]) / (f.t - g.t)) : null));
  }

  Resize() {
    const r = $('view').getBoundingClientRect();
    this.view.Resize(Math.max(1, Math.floor(r.width)), Math.max(1, Math.floor(r.height)));
    this.Render();
  }

  Render() { this.view.Render(); }

  /// Draws frame i (clamped) in the 3D view, the HUD, the time line and the plot cursors.
  Show(i) {
    if (!this.frames.length) return;
    i = Math.max(0, Math.min(this.frames.length - 1, i));
    const f = this.frames[i];
    const prev = this.shownBase || f.base;  // the base drawn last (a live buffer's indices shift)
    this.index = i;
    this.shownBase = f.base;
    this.view.Update(f, this.Velocities(i));
    if (!this.cameraPlaced) {
      this.view.camera.position.set(f.base[0] - 1.0, f.base[1] - 3.6, 2.3);
      this.controls.target.set(f.base[0] + 0.6, f.base[1], 0.5);
      this.cameraPlaced = true;
    } else if ($('follow').checked) {
      const dx = f.base[0] - prev[0], dy = f.base[1] - prev[1];
      this.view.camera.position.x += dx;
      this.view.camera.position.y += dy;
      this.controls.target.x += dx;
      this.controls.target.y += dy;
    }
    this.controls.update();
    if (!this.live) $('slider').value = String(i);
    $('time').textContent = `t = ${f.t.toFixed(3)} s`;
    const lines = [
      `mode ${MODE_NAMES[f.mode] || f.mode}${f.faults ? '  FAULTS 0x' + f.faults.toString(16) : ''}` +
        `   stance L${f.stance[0]} R${f.stance[1]}`,
      `fz L ${Fmt(f.fz[0], 0)} N  R ${Fmt(f.fz[1], 0)} N` +
        `   CoM−ref ${Fmt(f.com_error === null ? null : f.com_error * 100, 1)} cm`,
    ];
    if (f.obstacle_count > 0) lines.push(`clearance ${Fmt(f.clearance)} m   planner ${Fmt(f.planner_clearance)} m`);
    if (f.live) {
      const l = f.live;
      lines[1] = `v ${Fmt(l.velocity[0], 2)} ${Fmt(l.velocity[1], 2)} m/s   tick ${Fmt(f.tick_us, 0)} µs` +
        `   MPC ${l.mpc_iterations} it, ${l.mpc_failures} failed`;
      if (l.goal_active || l.goal_reached) {
        lines.push(`goal ${Fmt(l.goal[0], 2)} ${Fmt(l.goal[1], 2)} ${Fmt(l.goal[2], 2)}  ` +
          (l.goal_reached ? 'reached' : `${Fmt(l.goal_distance, 2)} m to go`));
      }
      lines.push(`heartbeat ${l.heartbeat_age < 0 ? '–' : Fmt(l.heartbeat_age, 2) + ' s'}   key ${l.key_loaded ? 'yes' : 'NO'}` +
        `   robot rejected ${l.commands_rejected} cmd, ${l.obstacles_rejected} obst`);
      lines.push(`obstacles: robot sees ${f.obstacle_count} (${['none yet', 'fresh', 'STALE'][l.obstacle_freshness]})` +
        `, ${l.obstacles_shown.length} verified sets drawn`);
      if (f.faults) lines[0] += `  first fault ${l.first_fault}`;
    }
    $('hud').textContent = lines.join('\n');
    for (const p of this.plots || []) p.Cursor(f.t);
    this.Render();
    api.index = i;
    api.t = f.t;
    if (this.live) api.liveBase = f.base;
  }

  Play() {
    if (this.live) { this.playing = true; $('play').textContent = '❚❚'; return; }
    if (this.index >= this.frames.length - 1) this.Show(0);
    this.playing = true;
    $('play').textContent = '❚❚';
    let last = performance.now();
    let simT = this.frames[this.index].t;
    const tick = (now) => {
      if (!this.playing) return;
      simT += (now - last) / 1000 * Number($('speed').value);
      last = now;
      const i = this.IndexAt(simT);
      if (i !== this.index) this.Show(i);
      if (i >= this.frames.length - 1) this.Pause(); else requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  Pause() {
    this.playing = false;
    $('play').textContent = '▶';
  }
}

async function OpenReplay(rel, fromCampaign) {
  const replay = await GetJson('/api/replay?run=' + encodeURIComponent(rel));
  if (fromCampaign) $('back').hidden = false;
  const v = new RunView(replay, replay.frames, false);
  const slider = $('slider');
  slider.max = String(replay.frames.length - 1);
  v.Show(0);
  $('status').textContent = `${replay.frames.length} frames, ${Fmt(replay.frames[replay.frames.length - 1].t, 2)} s`;
  Object.assign(api, {
    kind: 'run', frames: replay.frames.length, view: v,
    seek: (t) => v.Show(v.IndexAt(t)),
    obstacleBox: (k) => v.view.ScreenBox(v.view.obstacles[k]),
    obstacleCount: () => v.view.obstacles.filter((o) => o.visible).length,
    jointAngles: () => v.view.robot.Angles(),
  });
}

function OpenCampaign(c) {
  $('campaign-view').hidden = false;
  $('name').textContent = c.name;
  $('campaign-title').textContent = `campaign ${c.name} (${c.campaign_kind || 'runs'})`;
  const t = c.totals || {};
  $('campaign-totals').textContent = t.runs !== undefined
    ? `${t.successes} of ${t.runs} runs succeeded; failures first. Click a run to open it.` : 'Click a run to open it.';
  const fmtValue = (x) => (typeof x === 'number' && !Number.isInteger(x) ? Fmt(x, 2) : x);
  const fmtParams = (p) => Object.entries(p).map(([k, v]) => `${k} ${[].concat(v).map(fmtValue).join('/')}`).join(', ');
  $('runs').tBodies[0].replaceChildren(...c.runs.map((r) => {
    const tr = document.createElement('tr');
    tr.className = r.success ? 'success' : 'failure';
    tr.dataset.path = r.path;
    const cells = [r.index, r.seed ?? '–', r.success ? 'success' : 'FAILED', r.failure_class || '',
      fmtParams(r.parameters), r.fell ?? '–', r.collisions ?? '–', r.goal_reached ?? '–', Fmt(r.min_clearance_m),
      Fmt(r.sim_time_s, 2) + (r.viewable ? '' : ' (no log)')];
    cells.forEach((v, k) => {
      const td = document.createElement('td');
      td.textContent = String(v);
      if (k === 2) td.className = 'outcome';
      tr.append(td);
    });
    if (r.viewable) tr.addEventListener('click', () => { location.search = '?run=' + encodeURIComponent(r.path); });
    return tr;
  }));
  Object.assign(api, { kind: 'campaign', runs: c.runs.map((r) => ({ index: r.index, success: r.success })) });
}

function OpenLive() {
  const health = new LinkHealth();
  let view = null;
  let socket = null;
  let state = 'connecting';
  let drawPending = false;
  let link = null;  // the newest link status from the server (robot live mode: the bridge's counters)
  const startedAt = performance.now();
  const box = $('health');
  box.hidden = false;
  const connect = () => {
    socket = new WebSocket(`ws://${location.host}/ws`);
    state = 'connecting';
    socket.onopen = () => { state = 'open'; };
    socket.onclose = () => { state = 'closed'; setTimeout(connect, 2000); };
    socket.onmessage = (ev) => {
      let m;
      try { m = JSON.parse(ev.data); } catch (e) { ShowError('live: a message that is not JSON'); return; }
      if (m.type === 'link') { link = m.link; api.link = link; return; }
      if (m.type === 'header') {
        health.Reconnected();
        if (!view) view = new RunView(m.header, [], true);
        view.playing = true;
        api.kind = 'live';
        return;
      }
      if (m.type !== 'frame' || !view || !health.OnFrame(m.seq, performance.now())) return;
      const last = view.frames[view.frames.length - 1];
      if (last && m.frame.t < last.t) view.frames.length = 0;  // the source started again (a looping replay)
      view.frames.push(m.frame);
      while (view.frames.length && view.frames[0].t < m.frame.t - LIVE_BUFFER_S) view.frames.shift();
      if (view.playing && !drawPending) {  // one draw per display frame, however fast frames arrive
        drawPending = true;
        requestAnimationFrame(() => { drawPending = false; view.Show(view.frames.length - 1); });
      }
    };
  };
  connect();
  setInterval(() => {
    const s = health.State(performance.now());
    const age = s.age_ms === null ? '–' : (s.age_ms / 1000).toFixed(2) + ' s';
    box.className = state !== 'open' ? 'down' : s.age_ms === null || s.age_ms > 500 ? 'stale' : 'ok';
    let text = `link ${state}\nrate ${s.rate_hz.toFixed(1)} frames/s\nlast frame ${age} ago\n` +
      `received ${s.received}  dropped ${s.dropped}\nout of order ${s.out_of_order}`;
    if (link) {  // the robot's telemetry as the bridge sees it
      const rej = (c) => Object.entries(c.rejected).map(([k, v]) => `${k} ${v}`).join(', ') || 'none';
      if (link.bridge === 'died') {
        text += `\nBRIDGE DIED (exit ${link.bridge_rc}): ${link.bridge_message}\nrestarting in ${link.restart_in_s} s`;
        box.className = 'down';
      } else if (link.state) {
        const noTm = link.age_s < 0 ? (performance.now() - startedAt) / 1000 : link.age_s;
        if (link.age_s < 0 || link.age_s > 1) {
          text += `\nno telemetry for ${noTm.toFixed(0)} s (still listening)`;
          box.className = 'stale';
        }
        text += `\nrobot telemetry ${link.rate_hz.toFixed(0)} Hz, ${link.state.accepted} shown` +
          `\n  lost ${link.state.lost}  out of order ${link.state.out_of_order}  restarts ${link.state.restarts}` +
          `\nrejected telemetry: ${rej(link.state)}\nrejected obstacle sets: ${rej(link.obstacles)}` +
          `\nrejected events: ${rej(link.events)}`;
      }
    }
    box.textContent = text;
    api.health = { state, ...s };
    if (view) view.RefreshPlots();
    if (view && !api.ready && view.frames.length) api.ready = true;
  }, 250);
}

async function Main() {
  try {
    const info = await GetJson('/api/info');
    const params = new URLSearchParams(location.search);
    if (info.kind === 'live') {
      OpenLive();
      return;
    }
    if (params.has('run')) await OpenReplay(params.get('run'), info.kind === 'campaign');
    else if (info.kind === 'campaign') OpenCampaign(await GetJson('/api/campaign'));
    else await OpenReplay('', false);
    api.ready = true;
  } catch (e) {
    ShowError(String(e.message || e));
    api.failed = String(e.message || e);
  }
}

Main();
