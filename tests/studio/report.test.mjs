// The piece report of `anamorph demo` (the end-to-end test's) in a real browser: its press, optimiser
// and wall-thickness charts are Chart.js charts that can be read (a title, a
// legend, axes titled with their units, tick labels apart), drawn from data
// inlined in the page, with no request leaving it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { assertReadable, chartsOnPage, launch, shot } from './browser_helper.mjs';

test('piece report: readable interactive charts, self-contained', async () => {
  // The piece `anamorph demo` made in the end-to-end test (a ctest fixture).
  const piece = process.env.DEMO_PIECE;
  assert.ok(piece && fs.existsSync(path.join(piece, 'report', 'report.html')), `no demo piece at ${piece}`);
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1300, height: 900 } });
    const errors = [], requests = [];
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('request', (r) => { if (!/^(file|data):/.test(r.url())) requests.push(r.url()); });
    await page.goto(pathToFileURL(path.join(piece, 'report', 'report.html')).href);
    await page.waitForFunction(() => document.body.dataset.charts !== undefined, null, { timeout: 30000 });

    const charts = await chartsOnPage(page);
    assert.deepEqual(charts.map((c) => c.id), ['chart-press-0', 'chart-press-1', 'chart-optimize-0', 'chart-fab-0']);
    // The press runs for seconds at 50 Hz; the optimiser logs an iteration per move; 24 wall bins.
    const leastPoints = [100, 100, 2, 24];
    charts.forEach((chart, i) => {
      assertReadable(assert, chart);
      assert.ok(chart.points >= leastPoints[i], `${chart.id}: ${chart.points} points`);
    });
    const titles = charts.map((c) => c.axes.map((a) => a.title));
    assert.deepEqual(titles, [
      ['time (s)', 'pressure (bar)'],
      ['time (s)', 'dome height (mm)'],
      ['search iteration (count)', 'artifact energy E (px)'],
      ['wall thickness (mm)', 'samples (count)'],
    ]);
    // The press run reached its target: the height chart's legend names it.
    const summary = JSON.parse(fs.readFileSync(path.join(piece, 'press', 'summary.json'), 'utf8'));
    assert.ok(charts[1].legend.includes(`target ${summary.target_height_mm.toFixed(1)} mm`), charts[1].legend.join(', '));
    // The PNG each chart stands for is not shown a second time; the other pictures are.
    const images = await page.evaluate(() => [...document.images].map((i) => i.alt));
    for (const png of ['press/run.png', 'optimize/optimize_plot.png', 'fab/wall_histogram.png']) assert.ok(!images.includes(png), png);
    for (const png of ['scan/deviation.png', 'optimize/view_artifacts.png', 'fab/views.png']) assert.ok(images.includes(png), png);
    await page.locator('#press').scrollIntoViewIfNeeded();
    await shot(page, 'report-press');
    await page.locator('#fab').scrollIntoViewIfNeeded();
    await shot(page, 'report-fab');
    assert.deepEqual(requests, []);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});
