// The editor in a real browser: move the δ slider, see the preview and the
// bounding box change, save, reload (and restart the studio) and see the
// saved value.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { launch, makePiece, openEditor, previewShown, run, shot, startStudio } from './browser_helper.mjs';

async function readout(page) {
  return page.evaluate(async () => {
    const img = document.getElementById('preview-img');
    const bytes = new Uint8Array(await (await fetch(img.src)).arrayBuffer());
    let hash = 0;
    for (const b of bytes) hash = (hash * 31 + b) >>> 0;
    return {
      version: Number(img.dataset.version),
      size: document.getElementById('bbox-size').textContent,
      delta: document.getElementById('stat-delta').textContent,
      E: document.getElementById('stat-E').textContent,
      png: `${bytes.length}:${hash}`,
    };
  });
}

// The meshes the 3D view holds ("vertices faces", kept by view3d.js) once the
// deformed sculpture has arrived, and the counts the studio's PLY files declare.
async function meshesInView(page) {
  await page.waitForFunction(() => document.getElementById('view3d').dataset.deformed, null, { timeout: 60000 })
    .catch(async (e) => {
      const says = await page.evaluate(() => ['overlay', 'message'].map((id) => document.getElementById(id).textContent));
      throw new Error(`the 3D view has no deformed sculpture (${e.message}); the page says: ${says.join(' | ')}`);
    });
  return page.evaluate(async () => {
    const declared = async (which) => {
      const bytes = new Uint8Array(await (await fetch(`/api/pieces/editor/mesh/${which}`)).arrayBuffer());
      const header = new TextDecoder('latin1').decode(bytes.subarray(0, 1024)).split('end_header')[0];
      return `${header.match(/element vertex (\d+)/)[1]} ${header.match(/element face (\d+)/)[1]}`;
    };
    const view = document.getElementById('view3d').dataset;
    return { deformed: view.deformed, target: view.target, optics: view.optics,
             served: { deformed: await declared('deformed'), target: await declared('target') } };
  });
}

function assertMeshesShown(meshes) {
  assert.match(meshes.deformed, /^9600 [1-9]\d*$/, 'the deformed 400 × 24 torus knot is in the 3D view');
  assert.equal(meshes.deformed, meshes.served.deformed, 'the 3D view holds the served deformed mesh');
  assert.equal(meshes.target, meshes.served.target, 'the 3D view holds the served target');
  assert.match(meshes.optics, /^\d+ [1-9]\d*$/, 'the 3D view holds the optic');
}

test('editor: δ slider, preview, box, save and reload', async () => {
  const piece = makePiece('editor');
  let studio = await startStudio([piece]);
  const browser = await launch();
  try {
    const { page, errors } = await openEditor(browser, studio.url);
    const before = await readout(page);
    assert.equal(before.delta, '0.600');
    // Not sculpted yet: the zone panel says how to get one.
    await page.waitForFunction(() => document.getElementById('zone-status').dataset.state, null, { timeout: 30000 });
    assert.equal(await page.getAttribute('#zone-status', 'data-state'), 'missing');
    assert.match(before.size, /^\d+\.\d × \d+\.\d × \d+\.\d$/);  // to 0.1 mm
    assertMeshesShown(await meshesInView(page));
    await shot(page, 'editor-start');

    // Twenty key presses on the slider: a burst of input events, 0.01 each.
    await page.focus('#delta');
    for (let i = 0; i < 20; ++i) await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => document.getElementById('stat-delta').textContent === '0.800', null, { timeout: 60000 });
    const after = await readout(page);
    assert.ok(after.version > before.version, `version ${before.version} -> ${after.version}`);
    assert.notEqual(after.size, before.size, 'the deformed sculpture\'s box changes with δ');
    assert.notEqual(after.png, before.png, 'the preview image changes with δ');
    assert.equal(await page.inputValue('#delta-value'), '0.8');
    await shot(page, 'editor-delta-0.8');
    // Bursts are coalesced: fewer computations than events.
    const state = await page.evaluate(async () => (await fetch(`/api/pieces/editor/state`)).json());
    assert.equal(state.saved, false);
    assert.ok(state.previews_computed < 21, `${state.previews_computed} previews for 21 changes`);

    await page.click('#save');
    await page.waitForFunction(() => document.getElementById('saved-indicator').textContent === 'saved');
    await page.reload();
    await previewShown(page);
    assert.equal(await page.inputValue('#delta'), '0.8');
    assert.equal(await page.textContent('#saved-indicator'), 'saved');

    // A new studio reads the saved file.
    await studio.stop();
    studio = await startStudio([piece]);
    await page.goto(studio.url);
    await previewShown(page);
    assert.equal(await page.inputValue('#delta'), '0.8');
    assert.equal((await readout(page)).size, after.size);
    assertMeshesShown(await meshesInView(page));
    await shot(page, 'editor-after-restart');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    await studio.stop();
  }
});

test('editor: the viewing zone of the last sculpt, its sweet spot and heat map', async () => {
  const piece = makePiece('zone', 'sphere-mirror');
  run(['sculpt', piece, '--width', '128', '--height', '128', '--quiet']);
  const zone = JSON.parse(fs.readFileSync(path.join(piece, 'sculpt', 'summary.json'), 'utf8')).viewing_zone;
  assert.ok(zone.sweet_spot, 'sphere-mirror reads right from its design eye');
  const studio = await startStudio([piece]);
  const browser = await launch();
  try {
    const { page, errors } = await openEditor(browser, studio.url);
    await page.waitForFunction(() => document.getElementById('zone-status').dataset.state === 'sweet', null, { timeout: 30000 });
    const shown = await page.evaluate(() => {
      const img = document.getElementById('zone-img');
      return { text: document.getElementById('zone-status').textContent, sweet: JSON.parse(document.getElementById('zone-status').dataset.sweetSpot),
               hidden: img.hidden, complete: img.complete, width: img.naturalWidth, height: img.naturalHeight };
    });
    const s = zone.sweet_spot;
    assert.deepEqual(shown.sweet, { size_mm: s.size_mm, centre_floor_mm: s.centre_floor_mm });
    assert.ok(shown.text.includes(`sweet spot ${s.width_mm.toFixed(0)} × ${s.depth_mm.toFixed(0)} mm`), shown.text);
    assert.ok(shown.text.includes(`${zone.region.points} of ${zone.region.of} eye positions`), shown.text);
    await page.waitForFunction(() => document.getElementById('zone-img').naturalWidth > 0, null, { timeout: 30000 });
    const size = await page.evaluate(() => [document.getElementById('zone-img').naturalWidth, document.getElementById('zone-img').naturalHeight]);
    assert.deepEqual(size, [740, 366], 'the heat map of the 5 × 5 × 3 grid');
    assert.equal(shown.hidden, false);
    await page.locator('#zone-img').scrollIntoViewIfNeeded();
    await shot(page, 'editor-zone');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    await studio.stop();
  }
});

// What the page shows of both eyes: the target's dots and their counts as
// the 3D view holds them, the numbers, and the size for two eyes.
async function stereoShown(page) {
  return page.evaluate(() => {
    const view = document.getElementById('view3d').dataset;
    const size = document.getElementById('bbox-stereo-size');
    return { placed: view.stereoPlaced, unrealisable: view.stereoUnrealisable, counts: document.getElementById('stat-stereo').textContent,
             size: size.textContent, sizeMm: size.dataset.size, box: document.getElementById('bbox-size').textContent,
             dShown: !document.getElementById('row-D').hidden, D: document.getElementById('stat-D').textContent };
  });
}

// Pixels of the 3D view within 3 of each colour ("#rrggbb").
async function pixelsOf(page, colours) {
  return page.evaluate((wanted) => {
    const canvas = document.querySelector('#view3d canvas');
    const copy = document.createElement('canvas');
    Object.assign(copy, { width: canvas.width, height: canvas.height });
    const ctx = copy.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const data = ctx.getImageData(0, 0, copy.width, copy.height).data;
    return wanted.map((hex) => {
      const rgb = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
      let n = 0;
      for (let i = 0; i < data.length; i += 4)
        if (Math.abs(data[i] - rgb[0]) <= 3 && Math.abs(data[i + 1] - rgb[1]) <= 3 && Math.abs(data[i + 2] - rgb[2]) <= 3) ++n;
      return n;
    });
  }, colours);
}

test('editor: stereo placement shows the realisable volume, D and the size for two eyes', async () => {
  // sphere-mirror's knot 50 mm nearer the viewer: part of it in the
  // realisable volume in front of the ball, part too deep for both eyes.
  const piece = makePiece('stereo', 'sphere-mirror');
  const file = path.join(piece, 'installation.json');
  const inst = JSON.parse(fs.readFileSync(file, 'utf8').replace(/^\s*\/\/.*$/gm, ''));
  inst.sculpture.transform.translate = [95, -50, -60];
  fs.writeFileSync(file, JSON.stringify(inst, null, 2));
  const studio = await startStudio([piece]);
  const browser = await launch();
  try {
    const { page, errors } = await openEditor(browser, studio.url);
    await meshesInView(page).catch(() => {});  // the sphere-mirror knot has another size than assertMeshesShown's
    // δ/μ: no dots and no D, but the size for two eyes already.
    const delta = await stereoShown(page);
    assert.equal(delta.placed, undefined, 'no dots with δ/μ');
    assert.equal(delta.dShown, false);
    assert.match(delta.size, /^\d+\.\d × \d+\.\d × \d+\.\d$/);
    assert.notEqual(delta.size, delta.box, 'δ/μ puts the sculpture elsewhere than both eyes need');

    await page.selectOption('#placement', 'stereo');
    await page.waitForFunction(() => document.getElementById('view3d').dataset.stereoPlaced !== undefined, null, { timeout: 60000 });
    const shown = await stereoShown(page);
    const served = await page.evaluate(async () => {
      const flags = new Uint8Array(await (await fetch('/api/pieces/stereo/stereo')).arrayBuffer());
      const summary = await (await fetch('/api/pieces/stereo/preview', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: '{}' })).json();
      return { placed: flags.filter((f) => f === 1).length, unrealisable: flags.filter((f) => f === 2).length, summary };
    });
    assert.ok(served.placed > 0 && served.unrealisable > 0, `placed ${served.placed}, unrealisable ${served.unrealisable}`);
    assert.equal(Number(shown.placed), served.placed, 'green dots in the 3D view');
    assert.equal(Number(shown.unrealisable), served.unrealisable, 'magenta dots in the 3D view');
    assert.equal(served.summary.stereo.placed, served.placed);
    assert.equal(served.summary.stereo.unrealisable, served.unrealisable);
    assert.equal(shown.counts, `placed ${served.placed} / unrealisable ${served.unrealisable}`);
    assert.equal(shown.dShown, true);
    assert.equal(shown.D, String(served.summary.D));
    assert.ok(served.summary.D > 0);
    assert.equal(shown.sizeMm, JSON.stringify(served.summary.stereo.box.size_mm));
    assert.equal(shown.size, served.summary.stereo.box.size_mm.map((s) => s.toFixed(1)).join(' × '));
    assert.equal(shown.size, shown.box, 'full stereo placement: the box is the size for two eyes');
    assert.equal(shown.size, delta.size, 'the same size for two eyes as with δ/μ');
    await shot(page, 'editor-stereo');
    const [green, magenta] = await pixelsOf(page, [served.summary.stereo.colours.placed, served.summary.stereo.colours.unrealisable]);
    assert.ok(green > 20 && magenta > 20, `the dots are drawn in side_view.png's colours: ${green} green, ${magenta} magenta pixels`);

    // Back to δ/μ: the dots go, the size for two eyes stays.
    await page.selectOption('#placement', 'delta');
    await page.waitForFunction(() => document.getElementById('view3d').dataset.stereoPlaced === undefined, null, { timeout: 60000 });
    const back = await stereoShown(page);
    assert.equal(back.size, shown.size);
    assert.equal(back.dShown, false);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    await studio.stop();
  }
});
