// SPDX-License-Identifier: MIT
// A video of a run as the viewer shows it: strider-view serves the run, headless chromium draws each frame at its
// time (the camera following the robot), ffmpeg encodes the screenshots (H.264, yuv420p).
//   node tools/viewer/record_video.mjs RUN_DIR OUT.mp4 [--fps N] [--speed X] [--size WxH]
import { spawn } from 'node:child_process';
import { StartServer, LaunchChromium, OpenViewer } from './browser.mjs';

function Args(argv) {
  const usage = 'usage: node record_video.mjs RUN_DIR OUT.mp4 [--fps N (1-30)] [--speed X (0.1-10)] [--size WxH]';
  const o = { fps: 10, speed: 1, width: 960, height: 540, pos: [] };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i], v = argv[i + 1];
    if (a === '--fps') {
      o.fps = Number(v);
      i += 1;
      if (!(o.fps >= 1 && o.fps <= 30)) throw new Error('--fps must be in [1, 30]');
    } else if (a === '--speed') {
      o.speed = Number(v);
      i += 1;
      if (!(o.speed >= 0.1 && o.speed <= 10)) throw new Error('--speed must be in [0.1, 10]');
    } else if (a === '--size') {
      const m = /^(\d+)x(\d+)$/.exec(v || '');
      i += 1;
      if (!m || m[1] % 2 || m[2] % 2 || m[1] < 320 || m[2] < 240) {
        throw new Error('--size must be WxH, even, at least 320x240');
      }
      o.width = Number(m[1]);
      o.height = Number(m[2]);
    } else if (a.startsWith('-')) throw new Error(`unknown option '${a}'; ${usage}`);
    else o.pos.push(a);
  }
  if (o.pos.length !== 2) throw new Error(usage);
  return o;
}

async function Record(o) {
  const t0 = Date.now();
  const server = await StartServer([o.pos[0]]);
  const browser = await LaunchChromium();
  const ffmpeg = spawn('ffmpeg', ['-y', '-loglevel', 'error', '-f', 'image2pipe', '-framerate', String(o.fps),
    '-c:v', 'mjpeg', '-i', '-', '-c:v', 'libx264', '-preset', 'veryfast', '-crf', '28', '-pix_fmt', 'yuv420p',
    o.pos[1]], { stdio: ['pipe', 'inherit', 'inherit'] });
  const done = new Promise((resolve, reject) => {
    ffmpeg.once('error', (e) => reject(new Error(`ffmpeg: ${e.message} (tools/setup installs it)`)));
    ffmpeg.once('exit', (code) => (code === 0 ? resolve() : reject(new Error(`ffmpeg exited ${code}`))));
  });
  let frames = 0;
  try {
    const page = await OpenViewer(browser, server.url, o.width, o.height);
    const [first, last] = await page.evaluate(() => [window.strider.view.frames[0].t,
      window.strider.view.frames[window.strider.frames - 1].t]);
    for (let t = first; t <= last + 1e-9; t += o.speed / o.fps) {
      await page.evaluate((tt) => window.strider.seek(tt), t);
      const jpeg = await page.screenshot({ type: 'jpeg', quality: 85 });
      if (!ffmpeg.stdin.write(jpeg)) await new Promise((r) => ffmpeg.stdin.once('drain', r));
      frames += 1;
    }
    if (page.problems.length) throw new Error('the page reported: ' + page.problems.join('; '));
  } finally {
    ffmpeg.stdin.end();
    await browser.close();
    await server.Stop();
  }
  await done;
  console.log(`record_video: ${o.pos[1]}: ${frames} frames at ${o.fps} frames/s (${o.speed}x), ` +
    `${o.width}x${o.height}, recorded in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
}

try {
  await Record(Args(process.argv.slice(2)));
} catch (e) {
  console.error('record_video: ' + e.message);
  process.exit(e.message.startsWith('usage') || /must be|unknown option/.test(e.message) ? 2 : 1);
}
