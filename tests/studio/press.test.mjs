// The press dashboard in a real browser against the simulator: the charts
// grow and can be read (axes titled with units, tick labels apart), the stop
// button vents.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { assertReadable, chartsOnPage, launch, makePiece, shot, startStudio } from './browser_helper.mjs';

// The stock press configuration with the timing limits of the press's own
// wire tests: this test is about the dashboard (plots, state, the stop), run
// in wall time beside a browser on a machine that may be busy, not about the
// deadlines of a real press (a late gauge line or a slow loopback reply
// would otherwise fault the run before the stop is pressed). The pump runs at
// a tenth of its stock flow, so the forming lasts far longer than the test
// needs to press the stop: on a loaded machine (a software-rendered 3D view
// in another test) the page can fall many seconds behind the run, and a run
// that had ended by itself left the stop nothing to stop.
function writePressConfig(piece) {
  const examples = path.join(process.env.ANAMORPH_SOURCE_DIR, 'examples', 'press');
  const config = JSON.parse(fs.readFileSync(path.join(examples, 'press.json'), 'utf8'));
  config.sheet.material = path.join(examples, '304.json');
  config.safety.gauge_max_age_ms = 1000;
  config.modbus.timeout_ms = 500;
  config.control.max_flow_l_min /= 10;
  config.control.fill_flow_l_min /= 10;
  fs.writeFileSync(path.join(piece, 'press.json'), JSON.stringify(config, null, 2));
}

// The fault codes the dashboard lists.
const faultCodes = (page) => page.evaluate(() => [...document.querySelectorAll('#faults li')].map((li) => li.textContent.split(':')[0]));

const samples = (page) => page.evaluate(() => Number(document.getElementById('samples-count').textContent));

test('press dashboard: live plot, stop, vented', async () => {
  const piece = makePiece('press');
  writePressConfig(piece);
  // The simulated PLC's watchdog as lenient as the limits above: a loaded
  // machine can stall the run's loop for more than the stock 300 ms.
  const studio = await startStudio([piece, '--press-simulator', '--press-watchdog-ms', '2000']);
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1300, height: 800 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(new URL('/piece/press/press', studio.origin).href);
    await page.waitForFunction(() => document.getElementById('link-badge').textContent === 'live');
    await page.click('#start');
    await page.waitForFunction(() => Number(document.getElementById('samples-count').textContent) > 50, null, { timeout: 60000 });
    const first = await samples(page);
    await page.waitForFunction((n) => Number(document.getElementById('samples-count').textContent) > n + 25, first, { timeout: 60000 });
    assert.ok((await samples(page)) > first, 'the plot grows');
    // The pressure plot has been drawn (coloured pixels on the dark background).
    const drawn = await page.evaluate(() => {
      const c = document.getElementById('plot-pressure');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i + 2] > 200 && d[i] < 150) ++n;  // the blue line
      return n;
    });
    assert.ok(drawn > 100, `${drawn} pixels of the pressure line`);
    // Three charts against time, each readable, each with this run's samples.
    const charts = await chartsOnPage(page);
    assert.deepEqual(charts.map((c) => c.id), ['plot-pressure', 'plot-height', 'plot-volume']);
    for (const chart of charts) {
      assertReadable(assert, chart);
      assert.equal(chart.axes.find((a) => a.id === 'x').title, 'time (s)');
      assert.ok(chart.points > 10, `${chart.id}: ${chart.points} points`);
    }
    assert.deepEqual(charts.map((c) => c.axes.find((a) => a.id === 'y').title), ['pressure (bar)', 'height (mm)', 'volume (L)']);
    await shot(page, 'press-running');
    // Nothing but the stop may end this run: a fault before it is a failure, with its cause.
    assert.deepEqual(await faultCodes(page), [], await page.textContent('#faults'));
    assert.notEqual(await page.textContent('#press-state'), 'faulted');

    assert.ok(await page.isDisabled('#start'), `the run is still going when the stop is pressed: ${await page.textContent('#press-state')}`);
    await page.click('#stop');
    await page.waitForFunction(() => document.getElementById('press-state').textContent === 'faulted', null, { timeout: 30000 });
    await page.waitForFunction(() => document.getElementById('vent-state').textContent.startsWith('open'));
    // The fault list can arrive in a later update than the state: wait for it, then check it.
    await page.waitForFunction(() => document.querySelectorAll('#faults li').length > 0, null, { timeout: 10000 });
    assert.deepEqual(await faultCodes(page), ['STOPPED'], await page.textContent('#faults'));
    assert.equal(await page.evaluate(() => getComputedStyle(document.querySelector('#faults li')).color), 'rgb(255, 90, 95)');
    await shot(page, 'press-stopped');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    await studio.stop();
  }
});
