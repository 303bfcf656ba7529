// Shared by the browser tests: the repository's paths, the sightline binary, Debian's chromium
// through playwright-core (which downloads nothing), a PNG decoder for screenshots, and the
// grey statistics the tests assert on.
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdtempSync, mkdirSync, existsSync, rmSync } from 'node:fs';
import { inflateSync } from 'node:zlib';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
export const shotDir = path.join(repoRoot, 'target', 'browser');
mkdirSync(shotDir, { recursive: true });

/// The binary: $SIGHTLINE_BIN, else the release build in $CARGO_TARGET_DIR or target/.
export function sightlineBin() {
  if (process.env.SIGHTLINE_BIN) return process.env.SIGHTLINE_BIN;
  const target = process.env.CARGO_TARGET_DIR ? path.resolve(repoRoot, process.env.CARGO_TARGET_DIR) : path.join(repoRoot, 'target');
  const bin = path.join(target, 'release', process.platform === 'win32' ? 'sightline.exe' : 'sightline');
  if (!existsSync(bin)) throw new Error(`${bin} is missing: run cargo build --release first`);
  return bin;
}

export const CHROMIUM_FLAGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  // WebGL2 without a GPU: ANGLE on SwiftShader.
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

/// A fresh chromium profile and page; every request that leaves 127.0.0.1 or file:// is
/// recorded in `external`. Watched, not intercepted: an intercepting route pauses every request
/// until this process answers it over the DevTools protocol, which adds tens of ms to each of
/// the viewer's frames while the test drives the mouse (and no user's browser does that).
export async function launch() {
  const userDataDir = mkdtempSync(path.join(os.tmpdir(), 'sightline-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_FLAGS,
    viewport: { width: 1150, height: 760 },
  });
  const external = [];
  context.on('request', (request) => {
    const u = new URL(request.url());
    if (u.protocol === 'file:' || u.protocol === 'data:' || u.protocol === 'blob:' || u.hostname === '127.0.0.1') return;
    external.push(u.href);
  });
  const page = context.pages()[0] || await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  return {
    context, page, external, errors,
    async close() { await context.close(); rmSync(userDataDir, { recursive: true, force: true }); },
  };
}

/// Runs `sightline args…`; resolves with its exit code and output.
export function run(args, opts = {}) {
  return new Promise((resolve, reject) => {
    const p = spawn(sightlineBin(), args, { stdio: ['ignore', 'pipe', 'pipe'], ...opts });
    let out = '', err = '';
    p.stdout.on('data', (d) => { out += d; });
    p.stderr.on('data', (d) => { err += d; });
    p.on('error', reject);
    p.on('close', (code) => resolve({ code, out, err }));
  });
}

/// Starts `sightline view SCENE --no-browser --port 0`; resolves with the process and the
/// address of its first stdout line.
export function startViewer(scene) {
  return new Promise((resolve, reject) => {
    const p = spawn(sightlineBin(), ['view', scene, '--no-browser', '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => { p.kill('SIGINT'); reject(new Error(`no address after 60 s: ${err}`)); }, 60000);
    p.stderr.on('data', (d) => { err += d; });
    p.stdout.on('data', (d) => {
      out += d;
      const nl = out.indexOf('\n');
      if (nl >= 0) {
        clearTimeout(timer);
        resolve({ process: p, firstLine: out.slice(0, nl), stderr: () => err });
      }
    });
    p.on('error', reject);
    p.on('close', (code) => { clearTimeout(timer); reject(new Error(`sightline view exited (${code}): ${err}`)); });
  });
}

/// Stops a viewer with SIGINT and waits for it (at most 10 s); resolves with its exit code.
export function stopViewer(v) {
  return new Promise((resolve) => {
    if (v.process.exitCode !== null) { resolve(v.process.exitCode); return; }
    const timer = setTimeout(() => { v.process.kill('SIGKILL'); resolve('killed'); }, 10000);
    v.process.removeAllListeners('close');
    v.process.on('close', (code, signal) => { clearTimeout(timer); resolve(code ?? signal); });
    v.process.kill('SIGINT');
  });
}

/// Decodes an 8-bit, non-interlaced PNG (grey, RGB, grey+alpha or RGBA) into RGBA bytes.
export function decodePng(buf) {
  const sig = [137, 80, 78, 71, 13, 10, 26, 10];
  sig.forEach((b, i) => { if (buf[i] !== b) throw new Error('not a PNG'); });
  let off = 8, width = 0, height = 0, type = 0, depth = 0, interlace = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const kind = buf.toString('latin1', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (kind === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      depth = data[8]; type = data[9]; interlace = data[12];
    } else if (kind === 'IDAT') idat.push(data);
    else if (kind === 'IEND') break;
    off += 12 + len;
  }
  if (depth !== 8 || interlace !== 0) throw new Error(`unsupported PNG: depth ${depth}, interlace ${interlace}`);
  const channels = { 0: 1, 2: 3, 4: 2, 6: 4 }[type];
  if (!channels) throw new Error(`unsupported PNG colour type ${type}`);
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const px = Buffer.alloc(height * stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; x++) {
      const a = x >= channels ? px[y * stride + x - channels] : 0;
      const b = y > 0 ? px[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? px[(y - 1) * stride + x - channels] : 0;
      let v = line[x];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      px[y * stride + x] = v & 255;
    }
  }
  const rgba = new Uint8Array(width * height * 4);
  for (let i = 0; i < width * height; i++) {
    const s = i * channels;
    if (channels === 1 || channels === 2) { rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = px[s]; rgba[4 * i + 3] = channels === 2 ? px[s + 1] : 255; }
    else { rgba[4 * i] = px[s]; rgba[4 * i + 1] = px[s + 1]; rgba[4 * i + 2] = px[s + 2]; rgba[4 * i + 3] = channels === 4 ? px[s + 3] : 255; }
  }
  return { width, height, rgba };
}

/// Mean and standard deviation of the grey level (0..1) of RGBA bytes over a region given as
/// fractions [x0, y0, x1, y1] of the image, and the number of distinct colours there.
export function greyStats(img, region = [0, 0, 1, 1]) {
  const [x0, y0, x1, y1] = [Math.floor(region[0] * img.width), Math.floor(region[1] * img.height), Math.ceil(region[2] * img.width), Math.ceil(region[3] * img.height)];
  let n = 0, sum = 0, sum2 = 0;
  const colours = new Set();
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = 4 * (y * img.width + x);
      const g = (img.rgba[i] + img.rgba[i + 1] + img.rgba[i + 2]) / (3 * 255);
      sum += g; sum2 += g * g; n++;
      if (colours.size < 5000) colours.add((img.rgba[i] << 16) | (img.rgba[i + 1] << 8) | img.rgba[i + 2]);
    }
  }
  const mean = sum / n;
  return { mean, std: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), colours: colours.size };
}

/// Counts pixels close to an sRGB colour (within `tol` per channel).
export function countColour(img, rgb, tol = 24) {
  let n = 0;
  for (let i = 0; i < img.width * img.height; i++) {
    if (Math.abs(img.rgba[4 * i] - rgb[0]) <= tol && Math.abs(img.rgba[4 * i + 1] - rgb[1]) <= tol && Math.abs(img.rgba[4 * i + 2] - rgb[2]) <= tol) n++;
  }
  return n;
}
