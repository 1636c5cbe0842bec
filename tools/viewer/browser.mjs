// SPDX-License-Identifier: MIT
// Shared by the viewer's browser tests and the demo video: strider-view as a child process, Debian's chromium
// headless (software WebGL) through playwright-core, and a PNG decoder for the screenshots.
import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import zlib from 'node:zlib';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
export const STRIDER_VIEW = path.join(HERE, 'strider-view');
export const CHROMIUM = process.env.STRIDER_CHROMIUM || '/usr/bin/chromium';
// No GPU here: WebGL through SwiftShader. The rest keeps chromium off the network (closed here, and a lab laptop
// may be offline): no component updates, sync or background requests.
const FLAGS = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
  '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];

/// Starts strider-view with args on a free port of 127.0.0.1; resolves to {url, proc, Stop()} once it listens.
export function StartServer(args, timeoutMs = 30000) {
  return new Promise((resolve, reject) => {
    const proc = spawn('/usr/bin/python3', [STRIDER_VIEW, ...args, '--port', '0'],
      { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => {
      proc.kill();
      reject(new Error(`strider-view did not start: ${err}`));
    }, timeoutMs);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/at (http:\/\/[^ ]+\/)/);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: m[1], proc,
          Stop: () => new Promise((r) => { proc.once('exit', r); proc.kill('SIGTERM'); }),
        });
      }
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.once('exit', (code) => { clearTimeout(timer); reject(new Error(`strider-view exited ${code}: ${err}`)); });
  });
}

/// Debian's chromium, headless; never a downloaded browser.
export function LaunchChromium() {
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args: FLAGS });
}

/// Opens url in a new page of the given size, recording console errors, page errors, failed requests and requests
/// to anywhere but the viewer's server (the page must work offline) in page.problems; waits until the viewer says
/// it is ready (window.strider.ready) or has failed.
export async function OpenViewer(browser, url, width = 960, height = 600) {
  const page = await browser.newPage({ viewport: { width, height } });
  const origin = new URL(url).origin;
  page.problems = [];
  page.on('request', (r) => {
    const u = r.url();
    if (!u.startsWith(origin + '/') && !u.startsWith('data:')) page.problems.push('request off the server: ' + u);
  });
  page.on('console', (m) => { if (m.type() === 'error') page.problems.push('console: ' + m.text()); });
  page.on('pageerror', (e) => page.problems.push('page error: ' + e.message));
  page.on('requestfailed', (r) => page.problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => { if (r.status() >= 400) page.problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  await page.goto(url);
  await WaitReady(page);
  return page;
}

export async function WaitReady(page, timeoutMs = 60000) {
  await page.waitForFunction(() => window.strider && (window.strider.ready || window.strider.failed),
    null, { timeout: timeoutMs });
  const failed = await page.evaluate(() => window.strider.failed);
  if (failed) throw new Error('the viewer failed: ' + failed);
}

/// {width, height, rgb: Uint8Array} of an 8-bit RGB/RGBA, non-interlaced PNG (what chromium's screenshots are).
export function DecodePng(buf) {
  let pos = 8, width = 0, height = 0, channels = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos), type = buf.toString('ascii', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || (data[9] !== 2 && data[9] !== 6) || data[12] !== 0)
        throw new Error('PNG: only 8-bit RGB/RGBA non-interlaced images are decoded');
      channels = data[9] === 6 ? 4 : 3;
    } else if (type === 'IDAT') idat.push(data);
    pos += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels, px = new Uint8Array(stride * height);
  for (let y = 0; y < height; ++y) {
    const f = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? px[y * stride + x - channels] : 0, b = y > 0 ? px[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? px[(y - 1) * stride + x - channels] : 0;
      let p = 0;
      if (f === 1) p = a; else if (f === 2) p = b; else if (f === 3) p = (a + b) >> 1;
      else if (f === 4) {
        const q = a + b - c, pa = Math.abs(q - a), pb = Math.abs(q - b), pc = Math.abs(q - c);
        p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      px[y * stride + x] = (line[x] + p) & 0xff;
    }
  }
  const rgb = new Uint8Array(width * height * 3);
  for (let i = 0; i < width * height; ++i) for (let k = 0; k < 3; ++k) rgb[i * 3 + k] = px[i * channels + k];
  return { width, height, rgb };
}
