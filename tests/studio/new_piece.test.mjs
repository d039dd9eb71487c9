// `anamorph new PIECE` then `anamorph studio PIECE` in a real browser: the
// editor opens on the dome predicted from press.json, says so, and renders a
// live preview of the sculpture in it; once a scanned mirror appears the
// studio traces that instead. Shown values are rounded to 0.1 mm (E to 0.1 px).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { launch, newPiece, openEditor, previewShown, run, shot, startStudio } from './browser_helper.mjs';

// The preview image as drawn: its size, how many pixels differ from its
// corner (the background), and a hash of its pixels.
async function previewPixels(page) {
  return page.evaluate(async () => {
    const img = document.getElementById('preview-img');
    await img.decode();
    const canvas = document.createElement('canvas');
    canvas.width = img.naturalWidth;
    canvas.height = img.naturalHeight;
    const context = canvas.getContext('2d');
    context.drawImage(img, 0, 0);
    const d = context.getImageData(0, 0, canvas.width, canvas.height).data;
    let differ = 0, hash = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 30) ++differ;
      hash = (hash * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
    }
    return { width: canvas.width, height: canvas.height, differ, hash };
  });
}

test('a new piece opens on its predicted dome, then on the scanned mirror', async () => {
  const piece = newPiece('fresh');
  // A viewer placed to more digits than matter, to see them rounded.
  const file = path.join(piece, 'installation.json');
  const text = fs.readFileSync(file, 'utf8');
  const edited = text.replace('"eye": [0, -1800, 100]', '"eye": [0.04321, -1800.26, 100]');
  assert.notEqual(edited, text, 'the installation of `anamorph new` has its viewer at [0, -1800, 100]');
  fs.writeFileSync(file, edited);

  const studio = await startStudio([piece]);
  const browser = await launch();
  try {
    const { page, errors } = await openEditor(browser, studio.url);

    // Labelled as predicted, with what it was predicted from.
    assert.equal(await page.textContent('#optics-source'),
                 'dome: PREDICTED, not scanned: scan/mirror.ply does not exist yet; predicted from press.json: ' +
                 'a 120 mm dome on the 1000 mm die (R = 1101.7 mm) is traced instead');
    assert.equal(await page.getAttribute('#optics-source .source', 'class'), 'source predicted');
    assert.match(await page.textContent('#optic0-legend'), /\(mirror, predicted\)/);

    // A live preview: the sculpture is seen in the predicted dome.
    const predicted = await previewPixels(page);
    assert.equal(predicted.width, 256);
    assert.equal(predicted.height, 256);
    assert.ok(predicted.differ > 300, `${predicted.differ} pixels of the preview show something`);
    const [mapped, total] = (await page.textContent('#stat-mapped')).split(' / ').map(Number);
    assert.equal(total, 600 * 32);
    assert.ok(mapped > 0, `${mapped} vertices seen through the dome`);

    // Shown to 0.1 mm: the number boxes, the box size, the constraint message.
    assert.equal(await page.inputValue('#eye-x-value'), '0');
    assert.equal(await page.inputValue('#eye-y-value'), '-1800.3');
    assert.match(await page.textContent('#bbox-size'), /^\d+\.\d × \d+\.\d × \d+\.\d$/);
    assert.match(await page.textContent('#stat-E'), /^\d+\.\d$/);  // pixels, to 0.1
    assert.doesNotMatch(await page.textContent('#stat-constraints'), /\d\.\d\d/);
    await shot(page, 'new-piece-predicted');

    // The mirror is scanned (here: a lower dome from `anamorph press dome`).
    run(['press', 'dome', path.join(piece, 'press.json'), '--out', path.join(piece, 'scan', 'mirror.ply'),
         '--height', '90', '--quiet']);
    await page.reload();
    await page.waitForFunction(() => document.getElementById('optics-source').textContent === 'dome: mesh scan/mirror.ply',
                               null, { timeout: 60000 });
    await previewShown(page);
    assert.equal(await page.getAttribute('#optics-source .source', 'class'), 'source');
    assert.doesNotMatch(await page.textContent('#optic0-legend'), /predicted/);
    const scanned = await previewPixels(page);
    assert.ok(scanned.differ > 300, `${scanned.differ} pixels of the preview show something`);
    assert.notEqual(scanned.hash, predicted.hash, 'the scanned mirror gives another preview');
    await shot(page, 'new-piece-scanned');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    await studio.stop();
  }
});
