// Issue 12, in a real browser: `sightline view` on the shipped room fire. The page loads, draws
// its first frame, follows the camera (mouse, WASD) and the time slider; the region in front of
// the plume darkens from t = 60 s to 240 s; in the opacity display a pixel's grey level is
// exp(−τ) of the API's τ for that pixel; screenshots go to target/browser/. No request leaves
// 127.0.0.1, and no assertion passes on a blank canvas.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { launch, run, startViewer, stopViewer, decodePng, greyStats, countColour, repoRoot, shotDir } from './lib.mjs';

const scene = path.join(repoRoot, 'examples', 'room_fire', 'scene.toml');
let viewer, browser, page, url;

before(async () => {
  viewer = await startViewer(scene);
  browser = await launch();
  page = browser.page;
});

after(async () => {
  if (browser) await browser.close();
  if (viewer) await stopViewer(viewer);
});

/// Waits until the full-resolution frame of the current camera and time is on screen.
async function waitStill(timeout = 60000) {
  await page.waitForFunction(() => {
    const v = window.sightlineViewer;
    const S = v && v.state;
    if (!v || !v.shown || !S) return false;
    const same = v.shown.eye.join(',') === S.eye.join(',') && v.shown.look_at.join(',') === S.look.join(',') && v.shown.ti === S.ti;
    return same && v.shown.quality === 'still';
  }, null, { timeout, polling: 50 });
}

async function canvasShot(name) {
  const buf = await page.locator('#view').screenshot();
  writeFileSync(path.join(shotDir, name), buf);
  return decodePng(buf);
}

/// The canvas's pixels, read back in the page (RGBA bytes, row 0 at the top).
async function canvasPixels() {
  const data = await page.evaluate(() => {
    const c = document.getElementById('view');
    const t = document.createElement('canvas');
    t.width = c.width; t.height = c.height;
    const ctx = t.getContext('2d');
    ctx.drawImage(c, 0, 0);
    return { w: c.width, h: c.height, px: Array.from(ctx.getImageData(0, 0, c.width, c.height).data) };
  });
  return { width: data.w, height: data.h, rgba: Uint8Array.from(data.px) };
}

async function setTime(t) {
  await page.evaluate((t) => {
    const S = window.sightlineViewer.state;
    let best = 0;
    S.times.forEach((x, i) => { if (Math.abs(x - t) < Math.abs(S.times[best] - t)) best = i; });
    const s = document.getElementById('time');
    s.value = String(best);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, t);
}

/// Medians (ms) of the parts of frames' times: the answer's arrival (request sent → body
/// received), decoding, upload and drawing on the page, and the server's own time.
function breakdown(ts) {
  const med = (xs) => { const v = xs.filter((x) => Number.isFinite(x)).sort((a, b) => a - b); return v.length ? v[Math.floor(v.length / 2)].toFixed(1) : '–'; };
  const server = (t) => (t.server ? (t.server.wait || 0) + (t.server.camera || 0) + (t.server.frame || 0) + (t.server.alpha || 0) : NaN);
  return `total ${med(ts.map((t) => t.ms))}, arrival ${med(ts.map((t) => t.arrive))} (page → server ${med(ts.map((t) => t.request))}, server ${med(ts.map(server))} of ${med(ts.map((t) => t.serverWall))} in the handler, server → page ${med(ts.map((t) => t.transfer))}), decode ${med(ts.map((t) => t.decode))}, upload+draw ${med(ts.map((t) => t.draw))}`;
}

function assertNotBlank(img, what) {
  const s = greyStats(img);
  assert.ok(s.std > 0.05, `${what}: the picture is nearly uniform (grey std ${s.std.toFixed(3)})`);
  assert.ok(s.colours >= 5, `${what}: only ${s.colours} colours`);
}

// The region in front of the plume: the middle of the image, from just above the horizon up.
const PLUME = [0.45, 0.3, 0.55, 0.55];

test('the first line is the address with a token; a page without it is refused', async () => {
  assert.match(viewer.firstLine, /^sightline view: http:\/\/127\.0\.0\.1:\d+\/\?token=[0-9a-f]{32}$/);
  url = viewer.firstLine.replace('sightline view: ', '');
  const bare = url.replace(/\?token=.*/, '');
  await page.goto(bare);
  await page.waitForFunction(() => document.getElementById('status').textContent.includes('token'));
  assert.equal(await page.evaluate(() => window.sightlineViewer.framesShown), 0);
  await page.goto(url.replace(/token=[0-9a-f]+/, 'token=' + '0'.repeat(32)));
  await page.waitForFunction(() => document.getElementById('status').textContent.includes('token is wrong'));
  assert.equal(await page.evaluate(() => window.sightlineViewer.framesShown), 0);
});

let dark60;
test('the first frame: the clear scene in 3-D with the smoke at t = 60 s over it', async () => {
  await page.goto(`${url}&t=60`);
  await waitStill();
  const shown = await page.evaluate(() => window.sightlineViewer.shown);
  assert.equal(shown.t, 60);
  assert.deepEqual([shown.width, shown.height], [720, 480]);
  const img = await canvasShot('view_t0060.png');
  assertNotBlank(img, 'the view at 60 s');
  dark60 = greyStats(img, PLUME).mean;
  // The clear scene alone: the room's colours, floor darker than the walls, the sign green.
  await page.check('input[name=display][value=clear]');
  const clear = await canvasShot('view_clear.png');
  assertNotBlank(clear, 'the clear scene');
  assert.ok(countColour(clear, [0, 231, 124], 40) > 20, 'the exit sign is drawn in green');
  await page.check('input[name=display][value=view]');
  assert.deepEqual(browser.errors, []);
});

test('the time slider: the region in front of the plume darkens from 60 s to 240 s', async () => {
  await setTime(240);
  await waitStill();
  assert.equal(await page.evaluate(() => window.sightlineViewer.shown.t), 240);
  const img = await canvasShot('view_t0240.png');
  console.log('# display', await page.evaluate(() => [window.sightlineViewer.state.display, JSON.stringify(window.sightlineViewer.shown)]));
  assertNotBlank(img, 'the view at 240 s');
  const dark240 = greyStats(img, PLUME).mean;
  assert.ok(dark240 < dark60 - 0.1, `grey in front of the plume: ${dark60.toFixed(3)} at 60 s, ${dark240.toFixed(3)} at 240 s`);
  const label = await page.textContent('#time-label');
  assert.match(label, /240/);
  // The page shows what the command renders: its view_NNNN.png of the same camera and time.
  const work = mkdtempSync(path.join(os.tmpdir(), 'sightline-view-cli-'));
  try {
    const text = readFileSync(scene, 'utf8')
      .replace(/^path = "data"$/m, `path = ${JSON.stringify(path.join(repoRoot, 'examples', 'room_fire', 'data'))}`)
      .replace(/^dir = .*$/m, 'dir = "out"')
      .replace(/^gallery_dir = .*$/m, '')
      .replace(/^start_s = .*$/m, 'times_s = [240.0]')
      .replace(/^(end_s|stride) = .*$/gm, '');
    writeFileSync(path.join(work, 'scene.toml'), text);
    const r = await run(['render', path.join(work, 'scene.toml'), '--quiet']);
    assert.equal(r.code, 0, r.err);
    const cli = decodePng(readFileSync(path.join(work, 'out', 'view_0000.png')));
    let sum = 0, n = 0;
    for (let y = 0; y < cli.height; y++) {
      for (let x = 0; x < cli.width; x++) {
        const X = Math.floor((x + 0.5) / cli.width * img.width), Y = Math.floor((y + 0.5) / cli.height * img.height);
        sum += Math.abs(img.rgba[4 * (Y * img.width + X)] - cli.rgba[4 * (y * cli.width + x)]);
        n++;
      }
    }
    assert.ok(sum / n < 6, `the page's view differs from the command's view_0000.png by ${(sum / n).toFixed(2)} grey levels on average`);
    console.log(`# page vs command view at 240 s: mean difference ${(sum / n).toFixed(2)} grey levels`);
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
  const stats = await page.textContent('#stat-mean');
  assert.ok(Number(stats) > 0.3, `mean opacity at 240 s: ${stats}`);
});

test("a pixel's grey level is exp(−τ) of the API's τ (opacity display)", async () => {
  await page.check('input[name=display][value=opacity]');
  await page.waitForTimeout(100);
  const shown = await page.evaluate(() => window.sightlineViewer.shown);
  const tau = await page.evaluate(async (s) => {
    const q = { t: String(s.t), eye: s.eye.join(','), look_at: s.look_at.join(','), width: String(s.width), height: String(s.height) };
    const r = await fetch(window.sightlineViewer.api('optical_depth', q));
    const buf = await r.arrayBuffer();
    const len = new DataView(buf).getUint16(8, true);
    return Array.from(new Float32Array(buf.slice(10 + len)));
  }, shown);
  assert.equal(tau.length, shown.width * shown.height);
  const img = await canvasPixels();
  writeFileSync(path.join(shotDir, 'view_opacity_t0240.png'), await page.locator('#view').screenshot());
  let checked = 0, smoky = 0, worst = 0;
  for (let y = 5; y < img.height; y += 37) {
    for (let x = 5; x < img.width; x += 41) {
      const col = Math.floor(x / img.width * shown.width), row = Math.floor(y / img.height * shown.height);
      const t = tau[row * shown.width + col];
      const grey = img.rgba[4 * (y * img.width + x)] / 255;
      const expected = Math.exp(-t);
      worst = Math.max(worst, Math.abs(grey - expected));
      checked++;
      if (1 - expected > 0.3) smoky++;
    }
  }
  assert.ok(worst <= 2 / 255, `grey vs exp(−τ): worst difference ${worst * 255} levels over ${checked} pixels`);
  assert.ok(smoky > 10 && smoky < checked, `${smoky} of ${checked} checked pixels have opacity > 0.3`);
  await page.check('input[name=display][value=view]');
});

test('the camera follows the mouse (orbit) and WASD (walk); moving frames come at 240×160', async () => {
  const before = await canvasPixels();
  const eye0 = await page.evaluate(() => window.sightlineViewer.state.eye.slice());
  const box = await page.locator('#view').boundingBox();
  await page.mouse.move(box.x + 360, box.y + 240);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) await page.mouse.move(box.x + 360 + 12 * i, box.y + 240);
  await page.mouse.up();
  const eye1 = await page.evaluate(() => window.sightlineViewer.state.eye.slice());
  assert.ok(Math.hypot(eye1[0] - eye0[0], eye1[1] - eye0[1]) > 1, `the eye orbits: ${eye0} → ${eye1}`);
  assert.ok(Math.abs(eye1[2] - eye0[2]) < 1e-6, 'a horizontal drag keeps the eye height');
  await waitStill();
  const after = await canvasShot('view_orbit.png');
  assertNotBlank(after, 'the orbited view');
  let diff = 0;
  for (let i = 0; i < before.rgba.length; i += 4) diff += Math.abs(before.rgba[i] - after.rgba[i]);
  assert.ok(diff / (before.rgba.length / 4) / 255 > 0.02, 'the picture changed with the camera');
  // Walk: W moves the eye forward, horizontally.
  await page.check('input[name=nav][value=walk]');
  await page.locator('#view').focus();
  const e0 = await page.evaluate(() => window.sightlineViewer.state.eye.slice());
  await page.keyboard.down('w');
  await page.waitForTimeout(600);
  await page.keyboard.up('w');
  const e1 = await page.evaluate(() => window.sightlineViewer.state.eye.slice());
  const step = Math.hypot(e1[0] - e0[0], e1[1] - e0[1]);
  assert.ok(step > 0.3, `W walks: ${e0} → ${e1}`);
  assert.ok(Math.abs(e1[2] - e0[2]) < 1e-9, 'the eye height stays fixed');
  await waitStill();
  const walked = await canvasShot('view_walk.png');
  assertNotBlank(walked, 'the view after walking');
  const timings = await page.evaluate(() => window.sightlineViewer.timings);
  const moving = timings.filter((t) => t.quality === 'moving').map((t) => t.ms).sort((a, b) => a - b);
  assert.ok(moving.length >= 2, 'frames came while moving');
  assert.ok(timings.filter((t) => t.quality === 'moving').every((t) => t.width === 240 && t.height === 160));
  const median = moving[Math.floor(moving.length / 2)];
  console.log(`# moving frames (240×160, 1 m case, headless chromium): median ${median.toFixed(0)} ms over ${moving.length}`);
  console.log(`# moving frames, where the time went (medians, ms): ${breakdown(timings.filter((t) => t.quality === 'moving'))}`);
  assert.ok(median < 3000, `moving frames take ${median} ms`);
});

test('under the cursor: τ, transmission and visibility distance', async () => {
  const box = await page.locator('#view').boundingBox();
  await page.mouse.move(box.x + 360, box.y + 150);
  const text = await page.textContent('#readout');
  assert.match(text, /^τ \d+\.\d{3} · transmission \d\.\d{3} · visibility \d+\.\d m$/);
  const [tau, tr] = text.match(/\d+\.\d+/g).map(Number);
  assert.ok(Math.abs(tr - Math.exp(-tau)) < 2e-3, text);
});

test('targets: visible or lost now, and the time of loss', async () => {
  await page.waitForFunction(() => {
    const rows = [...document.querySelectorAll('#targets tbody tr')];
    return rows.length === 4 && rows.every((r) => r.cells[3].textContent !== '…');
  }, null, { timeout: 60000 });
  const rows = await page.$$eval('#targets tbody tr', (trs) => trs.map((r) => [...r.cells].map((c) => c.textContent)));
  const centre = rows.find((r) => r[0] === 'window centre');
  assert.ok(centre, JSON.stringify(rows));
  assert.match(centre[3], /^\d+ s$/, 'the centre window is lost behind the plume');
  assert.ok(['visible', 'lost', 'not in view'].includes(centre[1]));
});

test('the floor map overlay', async () => {
  await page.selectOption('#map-select', 'exit sign');
  await page.waitForSelector('#map-box:not([hidden])');
  const buf = await page.locator('#map').screenshot();
  writeFileSync(path.join(shotDir, 'view_map.png'), buf);
  const img = decodePng(buf);
  assert.ok(countColour(img, [63, 196, 63], 30) > 100, 'green: where the sign is seen');
  assert.ok(countColour(img, [225, 63, 63], 30) > 10, 'red: where it is lost at 240 s');
  assert.match(await page.textContent('#map-caption'), /exit sign/);
  await page.selectOption('#map-select', '');
});

test('copy camera gives the [camera] block; the URL reopens the view paused at t', async () => {
  await page.click('#copy-camera');
  const toml = await page.textContent('#camera-toml');
  const eye = await page.evaluate(() => window.sightlineViewer.state.eye);
  assert.match(toml, /^\[camera\]\neye = \[-?\d+\.\d+, -?\d+\.\d+, -?\d+\.\d+\]\nlook_at = \[.*\]\nup = \[0\.0, 0\.0, 1\.0\]\nviewport_distance_m = 1\nviewport_width_m = 2\.4\nviewport_height_m = 1\.6\nresolution = \[240, 160\]\n$/);
  const written = toml.match(/eye = \[(.*)\]/)[1].split(', ').map(Number);
  written.forEach((v, i) => assert.ok(Math.abs(v - eye[i]) < 1e-4));
  // The page keeps the view in its address.
  await page.waitForFunction(() => new URLSearchParams(location.search).has('eye'), null, { timeout: 10000 });
  const shared = await page.evaluate(() => location.href);
  const q = new URL(shared).searchParams;
  assert.equal(Number(q.get('t')), 240);
  const first = await canvasPixels();
  const state = await page.evaluate(() => ({ eye: window.sightlineViewer.state.eye, ti: window.sightlineViewer.state.ti }));
  const other = await browser.context.newPage();
  const mainPage = page;
  page = other;
  try {
    await page.goto(shared);
    await waitStill();
    const reopened = await page.evaluate(() => ({ eye: window.sightlineViewer.state.eye, ti: window.sightlineViewer.state.ti, playing: window.sightlineViewer.state.playing }));
    assert.equal(reopened.ti, state.ti);
    assert.equal(reopened.playing, false);
    reopened.eye.forEach((v, i) => assert.ok(Math.abs(v - state.eye[i]) < 1e-3));
    const second = await canvasPixels();
    writeFileSync(path.join(shotDir, 'view_reopened.png'), await page.locator('#view').screenshot());
    let diff = 0;
    for (let i = 0; i < first.rgba.length; i += 4) diff += Math.abs(first.rgba[i] - second.rgba[i]);
    assert.ok(diff / (first.rgba.length / 4) / 255 < 0.02, 'the reopened view shows the same picture');
  } finally {
    await other.close();
    page = mainPage;
  }
});

test('play advances time, pause stops it', async () => {
  await setTime(100);
  await waitStill();
  const ti0 = await page.evaluate(() => window.sightlineViewer.state.ti);
  await page.click('#play');
  await page.waitForFunction((ti0) => window.sightlineViewer.state.ti >= ti0 + 2, ti0, { timeout: 30000 });
  await page.click('#play');
  const ti1 = await page.evaluate(() => window.sightlineViewer.state.ti);
  await page.waitForTimeout(500);
  assert.equal(await page.evaluate(() => window.sightlineViewer.state.ti), ti1, 'paused');
  await page.screenshot({ path: path.join(shotDir, 'view_page.png') });
});

// The speed figures, on the paper's 0.5 m case when ../shared holds it, else the
// shipped 1 m case: frames while the camera moves (a drag, 240×160, each frame traced for its
// own camera) and while time is scrubbed with the camera still (the camera's table kept).
// Printed, not asserted (a shared machine's timings); the frames must still come.
test('speed: moving frames and scrubbing on the paper case (figures printed)', async () => {
  const data = path.join(repoRoot, '..', 'shared', 'data', 'room_fire', 'openfoam_0.5m');
  const paper = existsSync(data);
  const work = mkdtempSync(path.join(os.tmpdir(), 'sightline-view-speed-'));
  const text = readFileSync(scene, 'utf8')
    .replace(/^path = "data"$/m, `path = ${JSON.stringify(paper ? data : path.join(repoRoot, 'examples', 'room_fire', 'data'))}`)
    .replace(/^dir = .*$/m, 'dir = "out"')
    .replace(/^gallery_dir = .*$/m, '');
  writeFileSync(path.join(work, 'scene.toml'), text);
  const v2 = await startViewer(path.join(work, 'scene.toml'));
  const mainPage = page;
  page = await browser.context.newPage();
  try {
    const u = v2.firstLine.replace('sightline view: ', '');
    await page.goto(`${u}&t=240`);
    await waitStill(120000);
    // Let the server finish what a still view starts (the targets' times of loss).
    await page.waitForFunction(() => {
      const rows = [...document.querySelectorAll('#targets tbody tr')];
      return rows.length > 0 && rows.every((r) => r.cells[3].textContent !== '…');
    }, null, { timeout: 120000 });
    await page.evaluate(() => { window.sightlineViewer.timings.length = 0; });
    const draws0 = await page.evaluate(() => [window.sightlineViewer.sceneDraws, window.sightlineViewer.framesShown]);
    const box = await page.locator('#view').boundingBox();
    await page.mouse.move(box.x + 360, box.y + 240);
    await page.mouse.down();
    for (let i = 1; i <= 30; i++) {
      await page.mouse.move(box.x + 360 + 4 * i, box.y + 240);
      await page.waitForTimeout(60);
    }
    await page.mouse.up();
    await page.waitForFunction(() => window.sightlineViewer.shown && window.sightlineViewer.shown.current, null, { timeout: 30000 });
    const moving = await page.evaluate(() => window.sightlineViewer.timings.filter((t) => t.quality === 'moving'));
    const draws1 = await page.evaluate(() => [window.sightlineViewer.sceneDraws, window.sightlineViewer.framesShown, window.sightlineViewer.twoStage]);
    console.log(`# speed: during the drag the scene was drawn ${draws1[0] - draws0[0]} times for ${draws1[1] - draws0[1]} frames shown (scene colour kept between frames: ${draws1[2]})`);
    assert.ok(moving.length >= 5, `${moving.length} frames came while moving`);
    assert.ok(moving.every((t) => t.width === 240 && t.height === 160));
    // Scrubbing: the camera still, the slider stepped as soon as each frame is shown.
    await waitStill(120000);
    await page.evaluate(() => { window.sightlineViewer.timings.length = 0; });
    const ti0 = await page.evaluate(() => window.sightlineViewer.state.ti);
    const steps = 20;
    for (let k = 1; k <= steps; k++) {
      const ti = (ti0 + k) % (await page.evaluate(() => window.sightlineViewer.state.times.length));
      await page.evaluate((ti) => {
        const s = document.getElementById('time');
        s.value = String(ti);
        s.dispatchEvent(new Event('input', { bubbles: true }));
      }, ti);
      await page.waitForFunction((ti) => window.sightlineViewer.shown && window.sightlineViewer.shown.ti === ti, ti, { timeout: 30000 });
    }
    const scrub = await page.evaluate(() => window.sightlineViewer.timings.filter((t) => t.quality === 'moving'));
    assert.equal(scrub.length, steps, 'one frame per step of the slider');
    const med = (ts) => { const v = ts.map((t) => t.ms).sort((a, b) => a - b); return v[Math.floor(v.length / 2)]; };
    const label = paper ? '0.5 m paper case' : '1 m case (no ../shared)';
    console.log(`# speed (${label}, headless chromium on SwiftShader): moving 240×160 median ${med(moving).toFixed(0)} ms over ${moving.length} frames; ${breakdown(moving)}`);
    console.log(`# speed (${label}): scrubbing median ${med(scrub.slice(2)).toFixed(0)} ms over ${scrub.length - 2} frames (the first two, which trace and then build the camera's table: ${scrub[0].ms.toFixed(0)}, ${scrub[1].ms.toFixed(0)} ms); ${breakdown(scrub.slice(2))}`);
    writeFileSync(path.join(shotDir, 'view_speed.png'), await page.locator('#view').screenshot());
    assert.deepEqual(await page.evaluate(() => window.sightlineViewer.errors), []);
  } finally {
    await page.close();
    page = mainPage;
    await stopViewer(v2);
    rmSync(work, { recursive: true, force: true });
  }
});

// An obstruction that disappears during the run (FDS HIDE_OBST): the committed two-mesh room
// with a HIDE_OBST line written here, removing the partition x = 4.9–5.0 m (mesh 1,
// obstruction 3) at 165 s. Looking at it from x = 2 m, the clear scene shows it at 150 s and the
// room behind it at 180 s: the pixels where it was change when the slider crosses 165 s, and
// change back when it returns.
test('HIDE_OBST: the 3-D scene shows the geometry of the current time', async () => {
  const work = mkdtempSync(path.join(os.tmpdir(), 'sightline-view-hide-'));
  const src = path.join(repoRoot, 'testdata', 'fds', 'room_fire_2mesh');
  mkdirSync(path.join(work, 'case'));
  for (const f of readdirSync(src)) copyFileSync(path.join(src, f), path.join(work, 'case', f));
  const smv = path.join(work, 'case', 'model.smv');
  writeFileSync(smv, readFileSync(smv, 'utf8') + '\nHIDE_OBST     1\n     3     165.00\n');
  writeFileSync(path.join(work, 'scene.toml'), [
    '[data]', `path = ${JSON.stringify(smv)}`,
    '[camera]', 'eye = [2.0, 1.5, 1.5]', 'look_at = [9.0, 1.5, 1.5]',
    'viewport_distance_m = 1.0', 'viewport_width_m = 2.4', 'viewport_height_m = 1.6', 'resolution = [240, 160]',
    '[output]', `dir = ${JSON.stringify(path.join(work, 'out'))}`,
    '[scene]', 'edges = true', '',
  ].join('\n'));
  const v2 = await startViewer(path.join(work, 'scene.toml'));
  const mainPage = page;
  page = await browser.context.newPage();
  try {
    const u = v2.firstLine.replace('sightline view: ', '');
    await page.goto(`${u}&t=150`);
    await waitStill();
    const scene = await page.evaluate(() => window.sightlineViewer.state.scene);
    assert.equal(scene.geometry_states.length, 2);
    await page.check('input[name=display][value=clear]');
    assert.equal(await page.evaluate(() => window.sightlineViewer.geometryState), 0);
    const before = await canvasPixels();
    writeFileSync(path.join(shotDir, 'view_hide_obst_t0150.png'), await page.locator('#view').screenshot());
    await setTime(180);
    await page.waitForFunction(() => window.sightlineViewer.geometryState === 1, null, { timeout: 10000 });
    const after = await canvasPixels();
    writeFileSync(path.join(shotDir, 'view_hide_obst_t0180.png'), await page.locator('#view').screenshot());
    // Where the partition was and the ceiling or floor now shows: bands above and below the
    // middle (at 2.9 m the partition fills the view from about 18 % to 82 % of its height;
    // behind it the far wall, 8 m away, spans only about 38 % to 62 %).
    const region = (img) => {
      const out = [];
      for (const [y0, y1] of [[0.21, 0.33], [0.67, 0.79]]) {
        for (let y = Math.floor(y0 * img.height); y < y1 * img.height; y += 3) {
          for (let x = Math.floor(0.34 * img.width); x < 0.66 * img.width; x += 3) out.push(img.rgba[4 * (y * img.width + x)]);
        }
      }
      return out;
    };
    const a = region(before), b = region(after);
    let changed = 0;
    a.forEach((g, i) => { if (Math.abs(g - b[i]) > 8) changed++; });
    assert.ok(changed > 0.9 * a.length, `${changed} of ${a.length} pixels where the partition was changed at 165 s`);
    assertNotBlank(before, 'the clear scene with the partition');
    assertNotBlank(after, 'the clear scene without it');
    // And back.
    await setTime(150);
    await page.waitForFunction(() => window.sightlineViewer.geometryState === 0, null, { timeout: 10000 });
    const again = region(await canvasPixels());
    assert.deepEqual(again, a, 'the partition is back before 165 s');
    assert.deepEqual(await page.evaluate(() => window.sightlineViewer.errors), []);
    console.log(`# HIDE_OBST: ${changed} of ${a.length} sampled pixels where the partition was changed when t crossed 165 s`);
  } finally {
    await page.close();
    page = mainPage;
    await stopViewer(v2);
    rmSync(work, { recursive: true, force: true });
  }
});

test('nothing left 127.0.0.1, and the page raised no error', async () => {
  assert.deepEqual(browser.external, []);
  assert.deepEqual(browser.errors, []);
  assert.deepEqual(await page.evaluate(() => window.sightlineViewer.errors), []);
});

test('Ctrl-C stops the server', async () => {
  const code = await stopViewer(viewer);
  assert.ok(code === 0 || code === 130, `exit: ${code}`);
  viewer = null;
});
