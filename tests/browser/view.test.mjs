// `brdfkit view` in a real browser: headless Chromium driven by
// playwright-core. Run by scripts/test_browser.sh (which installs both):
//
//   node --test tests/browser/view.test.mjs
//
// Environment: BRDFKIT_BIN (default target/release/brdfkit), CHROMIUM
// (default /usr/bin/chromium), BRDFKIT_SCREENSHOT (default
// target/browser/view.png; docs/view.png is one such screenshot).
//
// The highlight checks use geometry only, not brdfkit's code: on the
// orthographic sphere image (frame half-width 1.04, viewer +z) a glossy
// lobe peaks where the normal is the half vector of the light and the
// viewer, a Lambertian sphere where the normal is the light.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import readline from 'node:readline';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const require = createRequire(path.join(root, '.ci/node/'));
const { chromium } = require('playwright-core');
const bin = process.env.BRDFKIT_BIN || path.join(root, 'target/release/brdfkit');
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';
const shot = path.resolve(root, process.env.BRDFKIT_SCREENSHOT || 'target/browser/view.png');
const FRAME = 1.04;

function startServer() {
  const child = spawn(bin, ['view', 'fixtures/default.csv', '--port', '0'], {
    cwd: root,
    stdio: ['ignore', 'pipe', 'inherit'],
  });
  const url = new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no URL within 120 s')), 120_000);
    readline.createInterface({ input: child.stdout }).on('line', (line) => {
      if (/^http:\/\/127\.0\.0\.1:\d+\/$/.test(line)) {
        clearTimeout(timer);
        resolve(line);
      }
    });
    child.on('exit', (code) => reject(new Error(`brdfkit view exited with ${code}`)));
  });
  return { child, url };
}

// Pixel of the sphere image where the unit normal n faces the camera.
function pixelOf(n, size) {
  return [((n[0] / FRAME + 1) / 2) * size, ((1 - n[1] / FRAME) / 2) * size];
}

const norm = (v) => {
  const l = Math.hypot(...v);
  return v.map((x) => x / l);
};

// In the page: statistics of a loaded image (red channel): the share of
// non-black pixels, the centroid of the pixels within 2 levels of the
// brightest, and a hash of all pixels.
async function imageStats(page, id) {
  return page.evaluate((id) => {
    const img = document.getElementById(id);
    const c = document.createElement('canvas');
    c.width = img.naturalWidth;
    c.height = img.naturalHeight;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let lit = 0, max = 0, hash = 2166136261;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] + d[i + 1] + d[i + 2] > 0) lit++;
      max = Math.max(max, d[i]);
      hash = Math.imul(hash ^ d[i] ^ (d[i + 1] << 8) ^ (d[i + 2] << 16), 16777619) >>> 0;
    }
    let sx = 0, sy = 0, n = 0;
    for (let y = 0; y < c.height; y++) {
      for (let x = 0; x < c.width; x++) {
        if (d[(y * c.width + x) * 4] >= max - 2) {
          sx += x + 0.5;
          sy += y + 0.5;
          n++;
        }
      }
    }
    return { size: c.width, lit: lit / (c.width * c.height), max, peak: [sx / n, sy / n], hash, src: img.getAttribute('src') };
  }, id);
}

// Waits until every sphere (and the slice) shows its latest source.
async function settled(page) {
  await page.waitForFunction(() => {
    const imgs = [...document.querySelectorAll('img.sphere'), document.getElementById('slice')];
    return imgs.length > 1 && imgs.every((i) => i.dataset.state === 'loaded' && i.complete && i.naturalWidth > 0 && !i.dataset.next)
      && document.getElementById('error').dataset.value;
  }, null, { timeout: 60_000 });
}

function lightOf(src) {
  return new URL(src, 'http://x/').searchParams.get('light').split(',').map(Number);
}

function assertNear(got, want, tol, what) {
  const d = Math.hypot(got[0] - want[0], got[1] - want[1]);
  assert.ok(d <= tol, `${what}: peak at ${got.map((x) => x.toFixed(1))}, expected ${want.map((x) => x.toFixed(1))} (${d.toFixed(1)} px off)`);
}

test('brdfkit view in headless Chromium', { timeout: 180_000 }, async () => {
  const { child, url } = startServer();
  let browser;
  try {
    const base = await url;
    browser = await chromium.launch({ executablePath: chromiumPath, args: ['--no-sandbox'] });
    const page = await browser.newPage({ viewport: { width: 1400, height: 1100 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(base);
    await settled(page);

    // Every sphere loaded and is not blank; highlights where the geometry puts them.
    const ids = await page.$$eval('img.sphere', (xs) => xs.map((x) => x.id));
    const families = ['ashikhmin-shirley', 'blinn-phong', 'cook-torrance', 'gltf', 'lafortune',
      'lambert', 'low-abc', 'oren-nayar', 'phong', 'ward', 'ward-duer'];
    assert.deepEqual(ids.sort(), ['sphere-current', ...families.map((f) => `sphere-fit-${f}`)]);
    // the highlight's position is checked where the fit's lobe peaks at the
    // half vector (or, for Lambert, faces the light); the field's other
    // models fitted to this plastic may put their peak elsewhere
    const located = ['sphere-current', 'sphere-fit-cook-torrance', 'sphere-fit-lambert', 'sphere-fit-phong'];
    for (const id of ids) {
      const s = await imageStats(page, id);
      assert.equal(s.size, 256, id);
      if (!located.includes(id)) continue;
      // The disc of radius 1 in a frame of half-width 1.04 covers π/(4·1.04²) ≈ 73 %.
      assert.ok(s.lit > 0.6 && s.lit < 0.8, `${id}: ${(s.lit * 100).toFixed(1)} % lit`);
      assert.ok(s.max > 40, `${id}: brightest red ${s.max}`);
      const l = norm(lightOf(s.src));
      const h = norm([l[0], l[1], l[2] + 1]);
      const want = id === 'sphere-fit-lambert' ? pixelOf(l, s.size) : pixelOf(h, s.size);
      assertNear(s.peak, want, 6, id);
    }

    fs.mkdirSync(path.dirname(shot), { recursive: true });
    await page.screenshot({ path: shot, fullPage: true });

    // The roughness slider changes the edited sphere and the shown error.
    const before = await imageStats(page, 'sphere-current');
    const errBefore = await page.$eval('#error', (e) => [e.textContent, Number(e.dataset.value)]);
    assert.equal(await page.$eval('#model', (s) => s.value), 'cook-torrance', 'the best fit is selected');
    await page.locator('input[name="m"]').fill('900');
    await page.waitForFunction((old) => document.getElementById('error').textContent !== old, errBefore[0], { timeout: 30_000 });
    await settled(page);
    const after = await imageStats(page, 'sphere-current');
    const errAfter = await page.$eval('#error', (e) => [e.textContent, Number(e.dataset.value)]);
    assert.notEqual(after.src, before.src, 'a new sphere was requested');
    assert.notEqual(after.hash, before.hash, 'the sphere image changed');
    assert.ok(errAfter[1] > errBefore[1], `error rose away from the fit: ${errBefore[1]} → ${errAfter[1]}`);
    const m = JSON.parse(new URL(after.src, base).searchParams.get('material')).params.m;
    assert.ok(m > 0.5, `m = ${m}`);

    // Dragging on a sphere moves the light so the mirror highlight lands there.
    const box = await page.locator('#sphere-fit-cook-torrance').boundingBox();
    const target = [170, 95];
    await page.mouse.move(box.x + target[0], box.y + target[1]);
    await page.mouse.down();
    await page.mouse.up();
    await settled(page);
    const moved = await imageStats(page, 'sphere-fit-cook-torrance');
    assertNear(moved.peak, target, 6, 'highlight after dragging');

    // The download is the current material as JSON.
    const dl = await page.$eval('#download', async (a) => (await fetch(a.href)).text());
    assert.equal(JSON.parse(dl).model, 'cook-torrance');
    assert.ok(Math.abs(JSON.parse(dl).params.m - m) < 1e-12);

    // Reset to fit brings the fitted error back.
    await page.click('#reset');
    await page.waitForFunction((v) => Number(document.getElementById('error').dataset.value) === v, errBefore[1], { timeout: 30_000 });

    assert.deepEqual(errors, [], 'no script errors');
  } finally {
    if (browser) await browser.close();
    const exited = new Promise((resolve) => child.on('exit', (code, sig) => resolve(code ?? sig)));
    child.kill('SIGTERM');
    assert.equal(await exited, 143, 'stops on SIGTERM with 128 + 15');
  }
});
