// Issue 12, report.html in a real browser from file://: a render of the shipped room fire
// writes report.html; opened from disk it loads every figure from beside it (and nothing from
// elsewhere), its frame slider switches the composited view (the region in front of the plume
// darkens from t = 60 s to 240 s), the targets table gives times of loss, the floor map has axes
// and a legend; two runs write the same bytes, with no absolute path. Screenshots go to
// target/browser/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, mkdirSync, readFileSync, writeFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { launch, run, decodePng, greyStats, countColour, repoRoot, shotDir } from './lib.mjs';

let work, browser, page, out;

/// The shipped scene in `dir`, with its data named absolutely and its output in `dir/out`
/// (the same text wherever `dir` is).
function sceneIn(dir) {
  const text = readFileSync(path.join(repoRoot, 'examples', 'room_fire', 'scene.toml'), 'utf8')
    .replace(/^path = "data"$/m, `path = ${JSON.stringify(path.join(repoRoot, 'examples', 'room_fire', 'data'))}`)
    .replace(/^dir = .*$/m, 'dir = "out"')
    .replace(/^gallery_dir = .*$/m, '');
  const scene = path.join(dir, 'scene.toml');
  writeFileSync(scene, text);
  return scene;
}

before(async () => {
  work = mkdtempSync(path.join(os.tmpdir(), 'sightline-report-'));
  for (const name of ['a', 'b']) {
    const dir = path.join(work, name);
    mkdirSync(dir, { recursive: true });
    const r = await run(['render', sceneIn(dir), '--quiet']);
    assert.equal(r.code, 0, r.err);
  }
  out = path.join(work, 'a', 'out');
  browser = await launch();
  page = browser.page;
});

after(async () => {
  if (browser) await browser.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

async function shot(selector, name) {
  const buf = await page.locator(selector).screenshot();
  writeFileSync(path.join(shotDir, name), buf);
  return decodePng(buf);
}

async function slideTo(t) {
  await page.evaluate((t) => {
    const s = document.getElementById('frame');
    let best = 0;
    RUN.frames.forEach((f, i) => { if (Math.abs(Number(f.t) - t) < Math.abs(Number(RUN.frames[best].t) - t)) best = i; });
    s.value = String(best);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, t);
  await page.waitForFunction(() => document.getElementById('frame-img').complete);
}

test('two runs write the same report.html, with no absolute path and nothing from the network', () => {
  const a = readFileSync(path.join(out, 'report.html'), 'utf8');
  const b = readFileSync(path.join(work, 'b', 'out', 'report.html'), 'utf8');
  assert.equal(a, b, 'deterministic');
  for (const abs of [work, repoRoot, os.tmpdir()]) {
    const escaped = abs.replace(/[.*+?^${}()|[\]\\]/g, '\\$&');
    assert.doesNotMatch(a, new RegExp(`(^|[^.\\w])${escaped}`), `an absolute path (${abs})`);
  }
  assert.doesNotMatch(a, /<script[^>]+src=|<link[^>]+href=|@import|url\(/i, 'no external script, style or font');
  assert.doesNotMatch(a, /(src|href)="(https?:)?\/\//i, 'no image from elsewhere');
  assert.doesNotMatch(a, /\b20\d\d-\d\d-\d\d\b/, 'no date');
  const manifest = JSON.parse(readFileSync(path.join(out, 'run.json'), 'utf8'));
  assert.ok(manifest.files.some((f) => f.path === 'report.html'), 'run.json lists report.html');
  for (const input of manifest.inputs.slice(0, 5)) {
    assert.ok(a.includes(input.sha256), `the report gives the SHA-256 of ${input.path}`);
    assert.ok(a.includes(input.path), `the report names ${input.path} as run.json does`);
  }
});

test('from file://, every figure loads from beside the page', async () => {
  await page.goto(pathToFileURL(path.join(out, 'report.html')).href);
  await page.waitForLoadState('load');
  const images = await page.$$eval('img', (imgs) => imgs.map((i) => ({ src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0 })));
  assert.ok(images.length >= 6, JSON.stringify(images));
  for (const i of images) assert.ok(i.ok, `${i.src} did not load`);
  assert.deepEqual(browser.external, []);
  assert.deepEqual(browser.errors, []);
  await page.screenshot({ path: path.join(shotDir, 'report_page.png'), fullPage: true });
  const text = await page.textContent('#run');
  for (const want of ['sightline version', 'scene.toml', 'SHA-256', 'optics as applied', '10 m²/g', 'Warnings']) {
    assert.ok(text.includes(want), `"What was run" says ${want}`);
  }
});

test('the plots are drawn, with captions', async () => {
  for (const [sel, name] of [['#plots figure:nth-of-type(1) img', 'report_lambda.png'], ['#plots figure:nth-of-type(2) img', 'report_opacity.png']]) {
    const img = await shot(sel, name);
    const s = greyStats(img);
    assert.ok(s.std > 0.05 && s.colours > 5, `${name} is not blank`);
  }
  const captions = await page.$$eval('figcaption', (c) => c.map((x) => x.textContent));
  assert.ok(captions.length >= 6);
  assert.ok(captions[0].includes('λ(t)') && /A marks its maximum/.test(captions[0]), captions[0]);
});

test('the frame slider: the region in front of the plume darkens from 60 s to 240 s', async () => {
  await slideTo(60);
  assert.match(await page.getAttribute('#frame-img', 'src'), /^view_0012\.png$/);
  const a = await shot('#frame-img', 'report_frame_t0060.png');
  const s60 = greyStats(a, [0.45, 0.3, 0.55, 0.55]);
  assert.ok(greyStats(a).std > 0.05, 'the 60 s view is not blank');
  await slideTo(240);
  assert.match(await page.getAttribute('#frame-img', 'src'), /^view_0048\.png$/);
  assert.match(await page.textContent('#frame-label'), /t = 240 s/);
  const b = await shot('#frame-img', 'report_frame_t0240.png');
  const s240 = greyStats(b, [0.45, 0.3, 0.55, 0.55]);
  assert.ok(s240.mean < s60.mean - 0.1, `grey in front of the plume: ${s60.mean.toFixed(3)} → ${s240.mean.toFixed(3)}`);
  // The opacity pictures, black = opaque.
  await page.check('input[name=kind][value=opacity]');
  await page.waitForFunction(() => document.getElementById('frame-img').complete && document.getElementById('frame-img').src.includes('opacity_0048'));
  const o = await shot('#frame-img', 'report_opacity_t0240.png');
  assert.ok(greyStats(o, [0.45, 0.1, 0.55, 0.3]).mean < 0.3, 'opaque smoke under the ceiling at 240 s');
  await page.check('input[name=kind][value=view]');
});

test('the targets table gives the time of loss', async () => {
  const rows = await page.$$eval('#targets tbody tr', (trs) => trs.map((r) => [...r.cells].map((c) => c.textContent)));
  assert.equal(rows.length, 4);
  const csv = readFileSync(path.join(out, 'targets.csv'), 'utf8').trim().split('\n').slice(1).map((l) => l.split(','));
  for (const r of rows) {
    const lost = csv.find((c) => c[2] === r[0] && c[7] === '0');
    if (lost) assert.equal(r[6], `${Math.round(Number(lost[1]))} s`, r[0]);
    else assert.match(r[6], /visible throughout|not in view/, r[0]);
  }
  assert.ok(rows.some((r) => /^\d+ s$/.test(r[6])), 'a window is lost behind the plume');
});

test('the floor map has axes, a legend, and follows the slider', async () => {
  await slideTo(300);
  // The map figures are PNGs drawn with axes in metres, a legend, the targets and the time.
  assert.match(await page.getAttribute('#map-img-0', 'src'), /map_exit_sign_0060\.png/);
  const loaded = await page.$eval('#map-img-0', (i) => i.complete && i.naturalWidth > 600);
  assert.ok(loaded, 'the map figure is loaded and larger than the bare grid');
  assert.ok(await page.$eval('#loss-img-0', (i) => i.complete && i.naturalWidth > 600), 'the time-of-loss map');
  assert.match(await page.textContent('#loss-caption-0'), /Time of loss/);
  const img = await shot('#maps figure:first-of-type', 'report_map.png');
  assert.ok(countColour(img, [63, 196, 63], 30) > 500, 'green: where the sign is seen');
  assert.ok(countColour(img, [225, 63, 63], 30) > 50, 'red: where it is lost');
  assert.match(await page.textContent('#map-caption-0'), /t = 300 s: \d+ % of the floor sees it/);
  assert.deepEqual(browser.external, []);
});
