// SPDX-License-Identifier: MIT
// The viewer in a real browser (Debian's chromium, headless, software WebGL): a short lockstep run, a campaign
// directory and a live replay, checked from screenshots and the page's own state.
//   node browser_test.mjs REPO_ROOT DATA_DIR   (DATA_DIR from make_test_runs.py; screenshots go to DATA_DIR/shots)
import fs from 'node:fs';
import path from 'node:path';

const [root, data] = process.argv.slice(2);
if (!root || !data) {
  console.error('usage: node browser_test.mjs REPO_ROOT DATA_DIR');
  process.exit(2);
}
const { StartServer, LaunchChromium, OpenViewer, WaitReady, DecodePng } =
  await import(path.join(root, 'tools/viewer/browser.mjs'));
const shots = path.join(data, 'shots');
fs.mkdirSync(shots, { recursive: true });

const results = [];
async function Check(name, fn) {
  const t0 = Date.now();
  try {
    await fn();
    results.push(true);
    console.log(`PASS ${name} (${Date.now() - t0} ms)`);
  } catch (e) {
    results.push(false);
    console.log(`FAIL ${name}: ${e.message}`);
  }
}
function Expect(cond, message) { if (!cond) throw new Error(message); }

async function Shot(page, name) {
  const buf = await page.screenshot({ path: path.join(shots, name + '.png') });
  return DecodePng(buf);
}

// Fraction of pixels inside (or outside) a box whose colour differs between two screenshots by more than 24 in a
// channel. The box is clipped to the image; `margin` grows it (for the outside count: antialiased edges).
function DiffFraction(a, b, box, inside, margin = 0) {
  const x0 = Math.max(0, Math.floor(box.x0 - margin)), x1 = Math.min(a.width, Math.ceil(box.x1 + margin));
  const y0 = Math.max(0, Math.floor(box.y0 - margin)), y1 = Math.min(a.height, Math.ceil(box.y1 + margin));
  let n = 0, diff = 0;
  for (let y = 0; y < a.height; ++y) {
    for (let x = 0; x < a.width; ++x) {
      const inBox = x >= x0 && x < x1 && y >= y0 && y < y1;
      if (inBox !== inside) continue;
      const i = (y * a.width + x) * 3;
      n += 1;
      if (Math.max(Math.abs(a.rgb[i] - b.rgb[i]), Math.abs(a.rgb[i + 1] - b.rgb[i + 1]),
        Math.abs(a.rgb[i + 2] - b.rgb[i + 2])) > 24) diff += 1;
    }
  }
  return n ? diff / n : 0;
}

const LayerBox = (page, name) => page.evaluate((n) => {
  const v = window.strider.view.view;
  return v.ScreenBox(v.Layer(n));
}, name);

async function SetLayer(page, name, on) {
  await page.locator('#layer-' + name).setChecked(on);
}

// Screenshots with a layer shown and hidden (and shown again after).
async function ShotsWithout(page, layer, name) {
  const on = await Shot(page, name);
  await SetLayer(page, layer, false);
  const off = await Shot(page, `${name}_no_${layer}`);
  await SetLayer(page, layer, true);
  return [on, off];
}

async function SeekBySlider(page, t) {
  const frames = await page.evaluate(() => window.strider.frames);
  const rate = await page.evaluate(() => window.strider.view.header.frame_rate_hz);
  const i = Math.min(frames - 1, Math.round(t * rate));
  await page.locator('#slider').fill(String(i));
  return i;
}

const browser = await LaunchChromium();
const servers = [];
try {
  // ---- a run -------------------------------------------------------------------------------------------------
  const run = await StartServer([path.join(data, 'run')]);
  servers.push(run);
  let t0 = Date.now();
  const page = await OpenViewer(browser, run.url);
  console.log(`run page ready in ${Date.now() - t0} ms`);
  const summary = JSON.parse(fs.readFileSync(path.join(data, 'run', 'summary.json')));
  const logRows = fs.readFileSync(path.join(data, 'run', 'log.csv'), 'utf8').trim().split('\n').length - 1;

  await Check('run: one frame per 10 log rows, the page says what it draws', async () => {
    const frames = await page.evaluate(() => window.strider.frames);
    Expect(frames === Math.ceil(logRows / 10), `${frames} frames for ${logRows} log rows`);
    const line = await page.locator('#shown-line').textContent();
    Expect(/^legs: measured joint positions \(flight log/.test(line),
      `the notes line does not say the legs are the flight log's: '${line}'`);
  });

  // The page's kinematic tree (URDF joint origins and axes) at the logged joint angles puts each sole box on the
  // logged (ground-truth) sole: a check of the tree, of the log -> URDF joint map and of the knee driving both
  // hinges, at every 5th frame of the walk.
  await Check('run: the model at the logged joint angles stands on the logged soles at every frame (within 5 mm)',
    async () => {
      const worst = await page.evaluate(() => {
        const v = window.strider.view;
        let w = { d: 0, t: 0 };
        for (let i = 0; i < v.frames.length; i += 5) {
          v.Show(i);
          const f = v.frames[i];
          v.view.robot.footMeshes.forEach((m, k) => {
            m.updateWorldMatrix(true, false);
            const e = m.matrixWorld.elements;  // the sole box's centre is 4.5 mm above the sole
            const d = Math.hypot(e[12] - f.feet[k][0], e[13] - f.feet[k][1], e[14] - 0.0045 - f.feet[k][2]);
            if (d > w.d) w = { d, t: f.t, foot: k };
          });
        }
        return w;
      });
      Expect(worst.d < 0.005, `sole ${worst.foot} is ${(worst.d * 1000).toFixed(1)} mm off at t = ${worst.t}`);
    });

  await Check('run: the knees are drawn at the logged angle, both hinges, and it changes while walking', async () => {
    const at = async (t) => {
      await SeekBySlider(page, t);
      return page.evaluate(() => {
        const a = window.strider.jointAngles(), f = window.strider.view.frames[window.strider.index];
        const h = window.strider.view.header;
        return { jp: a.l_knee_fe_jp, jd: a.l_knee_fe_jd, logged: f.q[h.q_joints.indexOf('l_knee_fe_jd')] * h.q_unit };
      });
    };
    const a = await at(1.5), b = await at(2.0);  // left swing (knee bent) and left stance
    for (const k of [a, b]) {
      Expect(Math.abs(k.jp - k.logged) < 1e-9 && Math.abs(k.jd - k.logged) < 1e-9, `knee ${JSON.stringify(k)}`);
    }
    Expect(Math.abs(a.jd - b.jd) > 0.1, `left knee ${a.jd} rad at 1.5 s and ${b.jd} rad at 2.0 s`);
  });

  await page.locator('#follow').setChecked(false);  // a still camera from here on
  await SeekBySlider(page, 3.0);

  await Check('run: the robot is drawn where its model projects', async () => {
    const box = await LayerBox(page, 'robot');
    const [on, off] = await ShotsWithout(page, 'robot', 'run_t3');
    const inside = DiffFraction(on, off, box, true), outside = DiffFraction(on, off, box, false, 3);
    Expect(box.x1 - box.x0 > 20 && box.y1 - box.y0 > 40, `robot box too small ${JSON.stringify(box)}`);
    Expect(inside > 0.15, `only ${(inside * 100).toFixed(1)} % of the robot's box changed when it was hidden`);
    Expect(outside < 0.002, `${(outside * 100).toFixed(2)} % of the pixels outside the robot's box changed`);
  });

  await Check('run: the obstacle is drawn where it is logged', async () => {
    Expect(await page.evaluate(() => window.strider.obstacleCount()) === 1, 'one obstacle expected');
    const box = await page.evaluate(() => window.strider.obstacleBox(0));
    const layer = await LayerBox(page, 'obstacles');
    const [on, off] = await ShotsWithout(page, 'obstacles', 'run_t3');
    const inside = DiffFraction(on, off, box, true), outside = DiffFraction(on, off, layer, false, 3);
    // A sphere covers about 60 % of its projected bounding box; the robot's arm hides a part of it at t = 3 s.
    Expect(inside > 0.25, `only ${(inside * 100).toFixed(1)} % of the sphere's box changed when it was hidden`);
    Expect(outside < 0.002, `${(outside * 100).toFixed(2)} % of the pixels outside the obstacles changed`);
  });

  await Check('run: moving the time line moves the robot', async () => {
    await SeekBySlider(page, 1.0);
    const a = await Shot(page, 'run_t1');
    const boxA = await LayerBox(page, 'robot');
    const timeA = await page.locator('#time').textContent();
    await SeekBySlider(page, 3.9);
    const b = await Shot(page, 'run_t3.9');
    const boxB = await LayerBox(page, 'robot');
    const timeB = await page.locator('#time').textContent();
    const union = { x0: Math.min(boxA.x0, boxB.x0), y0: Math.min(boxA.y0, boxB.y0),
      x1: Math.max(boxA.x1, boxB.x1), y1: Math.max(boxA.y1, boxB.y1) };
    const changed = DiffFraction(a, b, union, true);
    Expect(timeA === 't = 1.000 s' && timeB === 't = 3.900 s', `time labels '${timeA}', '${timeB}'`);
    Expect(changed > 0.05, `only ${(changed * 100).toFixed(1)} % of the robot's region changed`);
    Expect((boxB.x0 + boxB.x1) / 2 > (boxA.x0 + boxA.x1) / 2 + 5, 'the robot did not move right (forward, +x)');
  });

  await Check('run: step buttons, play/pause and a click on a plot move the shown frame', async () => {
    const i0 = await page.evaluate(() => window.strider.index);
    await page.locator('#step-back').click();
    Expect(await page.evaluate(() => window.strider.index) === i0 - 1, 'step back');
    await page.locator('#step-fwd').click();
    await page.locator('#step-fwd').click();
    Expect(await page.evaluate(() => window.strider.index) === i0 + 1, 'step forward');
    await SeekBySlider(page, 0.5);
    const before = await page.evaluate(() => window.strider.t);
    await page.locator('#play').click();
    await page.waitForFunction((t) => window.strider.t > t + 0.05, before, { timeout: 10000 });
    await page.locator('#play').click();
    const paused = await page.evaluate(() => window.strider.t);
    await page.waitForTimeout(300);
    Expect(await page.evaluate(() => window.strider.t) === paused, 'still moving after pause');
    const plots = page.locator('#plots canvas');
    Expect(await plots.count() >= 4, `${await plots.count()} plots`);
    const bb = await plots.first().boundingBox();
    await plots.first().click({ position: { x: 34 + (bb.width - 38) * 0.75, y: bb.height / 2 } });
    const t = await page.evaluate(() => window.strider.t);
    Expect(Math.abs(t - 0.75 * summary.sim_time_s) < 0.1, `clicked at 75 % of the plot, shown t = ${t}`);
  });

  await Check('run: the page logged no errors', async () => {
    Expect(page.problems.length === 0, page.problems.join('; '));
  });
  await page.close();

  // ---- three obstacles (the flight log has them all; log.csv two) -----------------------------------------------
  const three = await StartServer([path.join(data, 'three')]);
  servers.push(three);
  const tpage = await OpenViewer(browser, three.url);
  await Check('three obstacles: all three drawn, each where the frame puts it', async () => {
    await tpage.locator('#follow').setChecked(false);
    await SeekBySlider(tpage, 1.4);
    Expect(await tpage.evaluate(() => window.strider.obstacleCount()) === 3, 'three obstacles expected');
    const d = await tpage.evaluate(() => {
      const v = window.strider.view, f = v.frames[window.strider.index];
      return v.view.obstacles.map((m, k) => Math.hypot(...f.obstacles[k].map((c, a) => c - m.position.getComponent(a))));
    });
    Expect(d.every((x) => x < 1e-6), `obstacle offsets ${d}`);
    await Shot(tpage, 'three');
  });
  await tpage.close();

  // ---- a campaign --------------------------------------------------------------------------------------------
  const camp = await StartServer([path.join(data, 'campaign')]);
  servers.push(camp);
  t0 = Date.now();
  const cpage = await OpenViewer(browser, camp.url);
  console.log(`campaign page ready in ${Date.now() - t0} ms`);
  const cjson = JSON.parse(fs.readFileSync(path.join(data, 'campaign', 'campaign.json')));
  await Check('campaign: the table lists every run, failures first, with the failure class', async () => {
    await Shot(cpage, 'campaign');
    const rows = await cpage.locator('#runs tbody tr').evaluateAll((trs) => trs.map((tr) => ({
      cls: tr.className, cells: [...tr.cells].map((td) => td.textContent) })));
    Expect(rows.length === cjson.runs.length, `${rows.length} rows for ${cjson.runs.length} runs`);
    const failed = cjson.runs.filter((r) => !r.success).map((r) => String(r.index));
    Expect(failed.length > 0 && failed.length < rows.length, 'the test campaign needs a failure and a success');
    Expect(rows.slice(0, failed.length).every((r) => r.cls === 'failure' && failed.includes(r.cells[0])),
      `the first rows are not the failures: ${JSON.stringify(rows)}`);
    Expect(rows[0].cells[3] === 'fell', `failure class '${rows[0].cells[3]}', expected 'fell'`);
  });
  await Check('campaign: a click on a run opens it', async () => {
    await cpage.locator('#runs tbody tr').first().click();
    await cpage.waitForURL(/\?run=runs%2F1$/);
    await WaitReady(cpage);
    const frames = await cpage.evaluate(() => window.strider.frames);
    const rows = fs.readFileSync(path.join(data, 'campaign/runs/1/log.csv'), 'utf8').trim().split('\n').length - 1;
    Expect(frames === Math.ceil(rows / 10), `${frames} frames for ${rows} rows`);
    Expect(await cpage.locator('#back').isVisible(), 'no way back to the campaign');
    // The fall run's faults (summary.json, in latch-table order) are listed by time; a click on the last one
    // shows the frame of the latest fault.
    const faults = JSON.parse(fs.readFileSync(path.join(data, 'campaign/runs/1/summary.json'))).faults;
    const items = cpage.locator('#events li.fault');
    Expect(faults.length > 0 && await items.count() === faults.length, `${await items.count()} fault events`);
    const last = faults.reduce((a, b) => (b.cycle > a.cycle ? b : a));
    await items.last().click();
    const t = await cpage.evaluate(() => window.strider.t);
    Expect(Math.abs(t - last.cycle / 1000) < 0.0101, `fault ${last.id} at cycle ${last.cycle}, shown t = ${t}`);
    await Shot(cpage, 'campaign_run1');
    Expect(cpage.problems.length === 0, cpage.problems.join('; '));
  });
  await cpage.close();

  // ---- live replay -------------------------------------------------------------------------------------------
  const live = await StartServer(['--live-replay', path.join(data, 'run')]);
  servers.push(live);
  t0 = Date.now();
  const lpage = await OpenViewer(browser, live.url);
  console.log(`live page ready in ${Date.now() - t0} ms`);
  await Check('live replay: frames arrive over the WebSocket and the link health is shown', async () => {
    const h0 = await lpage.evaluate(() => window.strider.health);
    const t0 = await lpage.evaluate(() => window.strider.t);
    // 50 frames/s are sent: 20 more arrive within 0.4 s on an idle machine; 15 s allows for a loaded one.
    await lpage.waitForFunction((n) => window.strider.health.received >= n, h0.received + 20, { timeout: 15000 });
    const h1 = await lpage.evaluate(() => window.strider.health);
    await Shot(lpage, 'live');
    Expect(h1.state === 'open', `link ${h1.state}`);
    Expect(h1.out_of_order === 0, `${h1.out_of_order} out of order`);
    Expect(await lpage.evaluate(() => window.strider.t) !== t0, 'the drawn frame did not change');
    const text = await lpage.locator('#health').textContent();
    Expect(/rate .* frames\/s/.test(text) && /dropped \d+/.test(text), `health panel '${text}'`);
    Expect(lpage.problems.length === 0, lpage.problems.join('; '));
  });
  await lpage.close();
} finally {
  await browser.close();
  for (const s of servers) await s.Stop();
}
const passed = results.filter((r) => r).length;
console.log(`${passed} passed, ${results.length - passed} failed`);
process.exit(passed === results.length && results.length > 0 ? 0 : 1);
