// SPDX-License-Identifier: MIT
// The live page in Debian's chromium (headless), called by live_test.py with strider-view --live running against
// the fake robot: the page draws live frames at the robot's pose, its link box shows the bridge's counters with the
// forged obstacle sets rejected (bad_mac), and it logs no errors.   node live_browser_check.mjs REPO URL MIN_X SHOT
import path from 'node:path';

const [root, url, minX, shot] = process.argv.slice(2);
const { LaunchChromium, OpenViewer } = await import(path.join(root, 'tools/viewer/browser.mjs'));
const browser = await LaunchChromium();
let ok = true;
const Check = (cond, what) => { console.log((cond ? 'ok   ' : 'FAIL ') + what); ok = ok && cond; };
try {
  const page = await OpenViewer(browser, url);
  await page.waitForFunction(() => window.strider.link && window.strider.link.state &&
    window.strider.health && window.strider.health.received > 10, null, { timeout: 20000 });
  const s = await page.evaluate(() => ({
    link: window.strider.link, health: window.strider.health,
    text: document.getElementById('health').textContent, hud: document.getElementById('hud').textContent,
  }));
  const x = await page.evaluate(() => {
    const v = document.querySelector('#three');
    return v && window.strider.kind === 'live' ? window.strider.t : null;
  });
  Check(x !== null, `the page draws live frames (t = ${x})`);
  Check(/rejected obstacle sets: .*bad_mac \d+/.test(s.text), 'the link box shows the forged obstacle sets: ' +
    s.text.split('\n').find((l) => l.startsWith('rejected obstacle')));
  Check(/robot telemetry \d+ Hz/.test(s.text) && s.health.received > 10, 'the link box counts telemetry');
  Check(s.hud.includes('goal') && s.hud.includes('mode'), 'the HUD shows mode and goal: ' + s.hud.split('\n')[0]);
  const baseX = await page.evaluate(() => window.strider.liveBase && window.strider.liveBase[0]);
  Check(baseX !== undefined && baseX >= Number(minX), `the robot drawn at the live pose x = ${baseX}`);
  await page.screenshot({ path: shot });
  Check(page.problems.length === 0, 'no page errors: ' + page.problems.join('; '));
} catch (e) {
  Check(false, 'live page: ' + e.message);
} finally {
  await browser.close();
}
process.exit(ok ? 0 : 1);
