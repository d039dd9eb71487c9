// Shared by the browser tests: a piece folder from an example, the studio
// program on an ephemeral loopback port, and Debian's chromium through
// playwright-core (installed into the build by npm ci).
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const env = (name) => {
  const value = process.env[name];
  if (!value) throw new Error(`${name} is not set: run this test through ctest`);
  return value;
};

export const artifacts = env('STUDIO_ARTIFACTS');
fs.mkdirSync(artifacts, { recursive: true });

// The piece folder is named `name`, which is also the piece's name in URLs.
export function makePiece(name, example = 'occluded') {
  const dir = path.join(artifacts, 'pieces', name);
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  fs.copyFileSync(path.join(env('ANAMORPH_SOURCE_DIR'), 'examples', example, 'installation.json'),
                  path.join(dir, 'installation.json'));
  return dir;
}

// Runs `anamorph ARGS` to its end; throws with its stderr when it fails.
export function run(args) {
  const r = spawnSync(env('ANAMORPH_PROGRAM'), args, { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`anamorph ${args.join(' ')} exited with ${r.status}:\n${r.stderr}`);
  return r.stdout;
}

// A piece folder straight from `anamorph new` (no press run, no scan).
export function newPiece(name) {
  const dir = path.join(artifacts, 'pieces', name);
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(path.dirname(dir), { recursive: true });
  run(['new', dir, '--quiet']);
  return dir;
}

// Starts `anamorph studio ARGS --port 0` and resolves with its address.
export function startStudio(args) {
  return new Promise((resolve, reject) => {
    const child = spawn(env('ANAMORPH_PROGRAM'), ['studio', ...args, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => { child.kill('SIGKILL'); reject(new Error(`studio did not start:\n${err}`)); }, 60000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/studio: (http:\/\/\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: m[1],
          origin: new URL(m[1]).origin,
          stderr: () => err,
          stop: () => new Promise((done) => { child.once('exit', done); child.kill('SIGTERM'); }),
        });
      }
    });
    child.stderr.on('data', (d) => { err += d; });
    child.once('exit', (code) => { clearTimeout(timer); reject(new Error(`studio exited with ${code}:\n${err}`)); });
  });
}

export async function launch() {
  const require = createRequire(path.join(env('STUDIO_NODE_MODULES'), 'noop.js'));
  const { chromium } = require('playwright-core');
  return chromium.launch({
    executablePath: env('STUDIO_CHROMIUM'),
    headless: true,
    // WebGL without a GPU: the software rasteriser.
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
}

export function shot(page, name) {
  return page.screenshot({ path: path.join(artifacts, `${name}.png`) });
}

// Resolves once the editor shows a preview of at least `minVersion`
// (its first preview on a new piece may take a while on a loaded machine).
export const previewShown = (page, minVersion = 1) =>
  page.waitForFunction((v) => Number(document.getElementById('preview-img').dataset.version || 0) >= v, minVersion,
                       { timeout: 60000 });

// A page on the editor at `url`, its first preview shown; `errors` collects
// the page's uncaught exceptions.
export async function openEditor(browser, url) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 850 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await previewShown(page);
  return { page, errors };
}

// Every Chart.js chart on the page, as the library laid it out: its title,
// legend, number of points, and per axis the title, the tick labels and the
// pairs of tick labels whose boxes overlap (measured in the tick font).
export const chartsOnPage = (page) => page.evaluate(() => {
  const charts = [];
  for (const canvas of document.querySelectorAll('canvas')) {
    const chart = window.Chart && window.Chart.getChart(canvas);
    if (!chart) continue;
    const axes = [];
    for (const scale of Object.values(chart.scales)) {
      const font = window.Chart.helpers.toFont(scale.options.ticks.font);
      chart.ctx.save();
      chart.ctx.font = font.string;
      const boxes = scale.ticks.map((tick, i) => {
        const label = Array.isArray(tick.label) ? tick.label.join(' ') : String(tick.label);
        const w = chart.ctx.measureText(label).width, h = font.lineHeight, at = scale.getPixelForTick(i);
        // Horizontal labels share a row; vertical ones a column (taken as one, the stricter test).
        return scale.isHorizontal() ? { label, x0: at - w / 2, x1: at + w / 2, y0: 0, y1: h }
                                    : { label, x0: 0, x1: w, y0: at - h / 2, y1: at + h / 2 };
      });
      chart.ctx.restore();
      const overlaps = [];
      for (let i = 0; i < boxes.length; ++i) {
        for (let j = i + 1; j < boxes.length; ++j) {
          const a = boxes[i], b = boxes[j];
          if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) overlaps.push(`${a.label} | ${b.label}`);
        }
      }
      axes.push({ id: scale.id, title: scale.options.title.display ? scale.options.title.text : '',
                  ticks: boxes.map((b) => b.label), overlaps });
    }
    charts.push({ id: canvas.id, title: chart.options.plugins.title.display ? chart.options.plugins.title.text : '',
                  legend: chart.legend.legendItems.map((item) => item.text),
                  points: chart.data.datasets.reduce((n, d) => n + d.data.length, 0), axes });
  }
  return charts;
});

// A chart a person can read: a title, a legend, and two axes, each titled
// with its unit in parentheses, with at least two tick labels, none overlapping.
export function assertReadable(assert, chart) {
  const what = `chart ${chart.id} "${chart.title}"`;
  assert.ok(chart.title, `${what} has a title`);
  assert.ok(chart.legend.length > 0 && chart.legend.every((t) => t), `${what} has a legend: ${chart.legend}`);
  assert.equal(chart.axes.length, 2, `${what} has two axes`);
  for (const axis of chart.axes) {
    assert.match(axis.title, /^\S.* \([^()]+\)$/, `${what} axis ${axis.id} is titled with its unit`);
    assert.ok(axis.ticks.length >= 2, `${what} axis ${axis.id} has tick labels: ${axis.ticks}`);
    assert.deepEqual(axis.overlaps, [], `${what} axis ${axis.id}: overlapping tick labels`);
  }
}
