// The fringe page in a real browser: on a piece with a rig it shows the
// served frames pixel for pixel (read back from the canvas and from a
// screenshot, at devicePixelRatio 1 and 2), steps through them in the
// sequence's order, runs them with the settle time set, its overlay hidden
// while the frames stand, and warns when the window is not the rig's screen;
// on a piece without a rig it says how to make one.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { launch, makePiece, shot, startStudio } from './browser_helper.mjs';

// A small screen, so a whole frame can be compared pixel by pixel.
const rigJson = {
  screen: { width_px: 320, height_px: 180, pitch_mm: 0.5 },
  fringes: { periods_px: [512, 64, 16], shifts: 4 },
  reference_fringes: { periods_px: [512, 128, 32], shifts: 3 },
  grey_levels: [0, 128, 255],
};
const W = 320, H = 180;

let studio, browser, listing;
const withRig = 'fringe-rig', withoutRig = 'fringe-none';

before(async () => {
  const piece = makePiece(withRig);
  fs.mkdirSync(path.join(piece, 'rig'));
  fs.writeFileSync(path.join(piece, 'rig', 'rig.json'), JSON.stringify(rigJson, null, 2));
  studio = await startStudio([piece, makePiece(withoutRig)]);
  browser = await launch();
  const res = await fetch(`${studio.origin}/api/pieces/${withRig}/fringes`);
  assert.equal(res.status, 200);
  listing = await res.json();
});

after(async () => {
  await browser?.close();
  await studio?.stop();
});

const pageUrl = (piece) => `${studio.origin}/piece/${piece}/fringes`;
const frames = (name) => listing.sequences.find((s) => s.name === name).frames;

async function openPage({ width, height, dpr = 1, piece = withRig }) {
  const page = await browser.newPage({ viewport: { width, height }, screen: { width, height }, deviceScaleFactor: dpr });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(pageUrl(piece));
  return { page, errors };
}

// Decodes a PNG (bytes as base64) in the page, without colour management:
// its size, the grey value of every pixel (red channel), and whether any
// pixel is not grey.
const decodeInPage = (page, base64) => page.evaluate(async (b64) => {
  const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }), { colorSpaceConversion: 'none' });
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d');
  context.drawImage(bitmap, 0, 0);
  const d = context.getImageData(0, 0, bitmap.width, bitmap.height).data;
  const grey = new Array(bitmap.width * bitmap.height);
  let colour = false;
  for (let i = 0; i < grey.length; ++i) {
    grey[i] = d[4 * i];
    if (d[4 * i + 1] !== d[4 * i] || d[4 * i + 2] !== d[4 * i]) colour = true;
  }
  return { width: bitmap.width, height: bitmap.height, grey, colour };
}, base64);

async function served(page, sequence, frame) {
  const res = await fetch(`${studio.origin}/api/pieces/${withRig}/fringes/${sequence}/${frame}.png`);
  assert.equal(res.status, 200, `${sequence}/${frame}.png`);
  return decodeInPage(page, Buffer.from(await res.arrayBuffer()).toString('base64'));
}

// What the canvas holds, as drawn.
const canvasPixels = (page) => page.evaluate(() => {
  const canvas = document.getElementById('frame-canvas');
  const d = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
  const grey = new Array(canvas.width * canvas.height);
  for (let i = 0; i < grey.length; ++i) grey[i] = d[4 * i];
  return { width: canvas.width, height: canvas.height, grey };
});

// What reached the screen: a screenshot in physical pixels.
const screenPixels = async (page) => decodeInPage(page, (await page.screenshot()).toString('base64'));

// Every pixel of `want` at the same place in `got` (which may be larger: the rest must be black).
function assertSamePixels(got, want, what) {
  const wrong = [];
  for (let y = 0; y < got.height; ++y) {
    for (let x = 0; x < got.width; ++x) {
      const expected = x < want.width && y < want.height ? want.grey[y * want.width + x] : 0;
      const value = got.grey[y * got.width + x];
      if (value !== expected && wrong.push(`(${x}, ${y}): ${value}, served ${expected}`) >= 5) break;
    }
    if (wrong.length >= 5) break;
  }
  assert.deepEqual(wrong, [], `${what}: pixels differ from the served frame`);
}

const shown = (page, frame) => page.waitForFunction(
  (f) => document.getElementById('frame-canvas').dataset.shown === f, frame, { timeout: 30000 });

async function showStage(page) {
  await page.click('#show');
  await shown(page, frames('measure')[0]);
}

test('frames are shown pixel for pixel, stepped in order, and run with the settle time', async () => {
  const { page, errors } = await openPage({ width: W, height: H });
  await page.waitForSelector('#fringe-controls', { state: 'visible' });
  assert.equal(await page.isVisible('#size-warning'), false, 'no size warning on a display of the rig\'s size');
  await shot(page, 'fringes-setup');
  assert.match(await page.textContent('#rig-status'), /screen 320 × 180 px/);
  // The page lists the server's sequences, in its order.
  assert.deepEqual(await page.$$eval('#sequence option', (o) => o.map((x) => x.textContent)),
                   listing.sequences.map((s) => `${s.name} (${s.frames.length} frames)`));
  assert.deepEqual(await page.$$eval('#frame-list li', (l) => l.map((x) => x.textContent.split(' ')[0])), frames('measure'));

  await showStage(page);
  assert.equal(await page.isVisible('#setup'), false, 'nothing but the stage while showing');
  assert.equal(await page.evaluate(() => getComputedStyle(document.getElementById('stage')).backgroundColor), 'rgb(0, 0, 0)');
  const overlay = await page.textContent('#frame-overlay');
  assert.match(overlay, /^measure 1 \/ 26 · black → rig\/measure\/black\.png/);
  assert.doesNotMatch(overlay, /physical pixels/, 'no size warning');
  await shot(page, 'fringes-stage');

  // Every frame of the measure sequence, stepped with the keys and clicks, in order.
  await page.keyboard.press('h');
  assert.equal(await page.isVisible('#frame-overlay'), false, 'H hides the name');
  const measure = frames('measure');
  for (let i = 1; i < measure.length; ++i) {
    if (i % 2) await page.keyboard.press('ArrowRight');
    else await page.mouse.click(W / 2, H / 2);
    await shown(page, measure[i]);
  }
  await page.keyboard.press('ArrowRight');  // the last frame stays
  await page.keyboard.press('ArrowLeft');
  await shown(page, measure[measure.length - 2]);
  await page.mouse.click(W / 2, H / 2, { button: 'right' });
  await shown(page, measure[measure.length - 3]);
  await page.keyboard.press('Home');
  await shown(page, measure[0]);

  // The drawn pixels are the served ones: black, white, the coarsest x and the finest y fringes.
  for (const i of [0, 1, 3, 25]) {
    await page.keyboard.press('Home');
    for (let k = 0; k < i; ++k) await page.keyboard.press('ArrowRight');
    await shown(page, measure[i]);
    const want = await served(page, 'measure', measure[i]);
    assert.equal(want.colour, false);
    assert.deepEqual([want.width, want.height], [W, H]);
    const drawn = await canvasPixels(page);
    assert.deepEqual([drawn.width, drawn.height], [W, H]);
    assertSamePixels(drawn, want, `canvas, ${measure[i]}`);
    const screen = await screenPixels(page);
    assert.deepEqual([screen.width, screen.height], [W, H]);
    assert.equal(screen.colour, false, 'a grey frame stays grey on the screen');
    assertSamePixels(screen, want, `screen, ${measure[i]}`);
  }
  // Not a trivial match: the coarse fringe spans well over a hundred code values.
  const distinct = new Set((await served(page, 'measure', measure[3])).grey).size;
  assert.ok(distinct > 100, `${measure[3]} has ${distinct} code values`);

  // A run: the reference sequence from its fifth-last frame, 150 ms each, the name hidden throughout.
  await page.keyboard.press('h');
  await page.keyboard.press('Escape');
  await page.waitForSelector('#setup', { state: 'visible' });
  await page.selectOption('#sequence', { label: `reference (${frames('reference').length} frames)` });
  const reference = frames('reference');
  const from = reference.length - 5;
  await page.click(`#frame-list li:nth-child(${from + 1})`);
  await page.fill('#settle-ms', '150');
  await page.evaluate(() => {
    window.shownDuringRun = [];
    const canvas = document.getElementById('frame-canvas');
    new MutationObserver(() => {
      if (canvas.dataset.shown) {
        window.shownDuringRun.push({ frame: canvas.dataset.shown, overlayHidden: document.getElementById('frame-overlay').hidden,
                                     at: performance.now() });
      }
    }).observe(canvas, { attributes: true, attributeFilter: ['data-shown'] });
  });
  await page.click('#start');
  await page.waitForFunction(() => document.getElementById('stage').dataset.run === 'done', null, { timeout: 60000 });
  const log = await page.evaluate(() => window.shownDuringRun);
  assert.deepEqual(log.map((e) => e.frame), reference.slice(from), 'every frame from the chosen one, in order');
  assert.ok(log.every((e) => e.overlayHidden), 'the name is hidden while the frames stand');
  for (let i = 1; i < log.length; ++i) {
    assert.ok(log[i].at - log[i - 1].at >= 149, `${log[i - 1].frame} stood ${log[i].at - log[i - 1].at} ms, at least the settle time`);
  }
  assert.equal(await page.isVisible('#frame-overlay'), true, 'the name is back after the run');
  assert.match(await page.textContent('#frame-overlay'), /run done: 5 frames, 150 ms each/);
  await page.keyboard.press('h');
  assertSamePixels(await screenPixels(page), await served(page, 'reference', 'grey_255'), 'screen after the run');
  assert.deepEqual(errors, []);
  await page.close();
});

test('at devicePixelRatio 2 each image pixel is one physical pixel', async () => {
  const { page, errors } = await openPage({ width: W / 2, height: H / 2, dpr: 2 });
  await page.waitForSelector('#fringe-controls', { state: 'visible' });
  assert.equal(await page.isVisible('#size-warning'), false, '160 × 90 CSS px at ratio 2 is the rig\'s screen');
  await showStage(page);
  await page.keyboard.press('h');
  const measure = frames('measure');
  for (let k = 0; k < 10; ++k) await page.keyboard.press('ArrowRight');
  await shown(page, measure[10]);  // fringe_x_p16_s0: 16 px period, which any scaling would blur
  assert.equal(measure[10], 'fringe_x_p16_s0');
  const screen = await screenPixels(page);
  assert.deepEqual([screen.width, screen.height], [W, H]);
  assertSamePixels(screen, await served(page, 'measure', measure[10]), 'screen at ratio 2');
  await shot(page, 'fringes-dpr2');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a window of another size is warned about', async () => {
  const { page, errors } = await openPage({ width: 400, height: 300 });
  await page.waitForSelector('#size-warning', { state: 'visible' });
  const warning = await page.textContent('#size-warning');
  assert.match(warning, /This display is 400 × 300 physical pixels/);
  assert.match(warning, /the rig's screen is 320 × 180/);
  await showStage(page);
  assert.match(await page.textContent('#frame-overlay'), /The window shows 400 × 300 physical pixels.*a black border is left/);
  await shot(page, 'fringes-size-warning');
  // Still pixel for pixel from the corner; the rest of the window is black.
  await page.keyboard.press('h');
  await page.keyboard.press('ArrowRight');
  await shown(page, 'white');
  const screen = await screenPixels(page);
  assert.deepEqual([screen.width, screen.height], [400, 300]);
  assertSamePixels(screen, await served(page, 'measure', 'white'), 'screen in a larger window');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a piece without a rig says how to make one; the index and the editor link the page', async () => {
  const { page, errors } = await openPage({ width: 1000, height: 700, piece: withoutRig });
  await page.waitForSelector('#no-rig', { state: 'visible' });
  assert.match(await page.textContent('#no-rig-message'), /no deflectometry rig: .*fringe-none\/rig\/rig\.json does not exist/);
  assert.match(await page.textContent('#no-rig'), /Setting up a real monitor and camera/);
  assert.equal(await page.isVisible('#fringe-controls'), false);
  await shot(page, 'fringes-no-rig');

  await page.goto(`${studio.origin}/`);
  await page.click(`a[href="/piece/${withRig}/fringes"]`);
  await page.waitForSelector('#fringe-controls', { state: 'visible' });
  await page.goto(`${studio.origin}/piece/${withRig}/`);
  await page.waitForFunction(() => document.getElementById('fringes-link').getAttribute('href') !== '#', null, { timeout: 60000 });
  assert.equal(await page.getAttribute('#fringes-link', 'href'), `/piece/${withRig}/fringes`);
  assert.deepEqual(errors, []);
  await page.close();
});
