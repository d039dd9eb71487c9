// The press dashboard: live charts from server-sent events, state, faults in
// red, and the stop button (also a plain form post, for a page without script).
import { api, pieceFromPath, tokenQuery } from '/static/api.js';

const piece = pieceFromPath();
const base = `/api/pieces/${encodeURIComponent(piece)}/press`;
const $ = (id) => document.getElementById(id);
const token = new URLSearchParams(location.search).get('token') || '';
let rows = [];   // [t, p, h, v]
let run = null;

$('stop-form').action = `${base}/stop`;
$('stop-token').value = token;
$('editor-link').href = `/piece/${encodeURIComponent(piece)}/${tokenQuery}`;
$('title').textContent = `Press — ${piece}`;

// One chart per quantity against time (charts.js, Chart.js), the series replaced as samples arrive.
const time = { title: 'time', unit: 's' };
const chartOf = (id, title, y, colour) => window.anamorphChart($(id), {
  title, x: time, y, series: [{ label: 'this run', x: [], y: [], colour, style: 'line' }],
}, 'dark');
const charts = [
  [chartOf('plot-pressure', 'Pressure', { title: 'pressure', unit: 'bar' }, '#5ab0ff'), 1],
  [chartOf('plot-height', 'Dome height', { title: 'height', unit: 'mm' }, '#f08a3c'), 2],
  [chartOf('plot-volume', 'Water pumped', { title: 'volume', unit: 'L' }, '#6fd08a'), 3],
];

function redraw() {
  const step = Math.max(1, Math.floor(rows.length / 1500));  // enough points for the chart's width
  const shown = rows.filter((_, i) => i % step === 0 || i === rows.length - 1);
  const t = shown.map((r) => r[0]);
  for (const [chart, column] of charts) window.anamorphChart.setSeries(chart, 0, t, shown.map((r) => r[column]));
  $('samples-count').textContent = rows.length;
}

// At most one redraw per quarter second, however fast the samples come: a
// slow machine drawing every event would fall behind and stop answering clicks
// (the stop button among them).
let redrawTimer = null;
function redrawSoon() {
  if (redrawTimer === null) redrawTimer = setTimeout(() => { redrawTimer = null; redraw(); }, 250);
}

function showStatus(s) {
  const el = $('press-state');
  el.textContent = s.state;
  el.className = 'big-state' + (s.state === 'faulted' ? ' red' : '');
  $('vent-state').textContent = s.vent === null ? '–' : s.vent ? 'open (vented)' : 'closed';
  $('vent-state').className = s.vent ? '' : 'red';
  if (s.last) {
    $('now-p').textContent = s.last.pressure_bar.toFixed(3);
    $('now-h').textContent = s.last.height_mm.toFixed(2);
    $('now-v').textContent = s.last.volume_l.toFixed(3);
  }
  $('faults').innerHTML = '';
  for (const f of s.faults) {
    const li = document.createElement('li');
    li.textContent = `${f.code}: ${f.message}`;
    $('faults').appendChild(li);
  }
  if (s.job.state === 'failed') $('message').textContent = s.job.error;
  $('start').disabled = s.running;
}

function connect() {
  const events = new EventSource(`${base}/events${tokenQuery}`);
  events.onopen = () => { $('link-badge').textContent = 'live'; $('link-badge').className = 'badge ok'; };
  events.onerror = () => { $('link-badge').textContent = 'reconnecting…'; $('link-badge').className = 'badge bad'; };
  events.addEventListener('samples', (e) => {
    const data = JSON.parse(e.data);
    if (data.run !== run) { run = data.run; rows = []; }
    rows.push(...data.rows);
    if (data.rows.length) redrawSoon();
  });
  events.addEventListener('status', (e) => showStatus(JSON.parse(e.data)));
}

$('stop-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  try {
    showStatus(await api(`${base}/stop`, { method: 'POST', body: {} }));
  } catch (err) {
    // The form post does not depend on what went wrong with the script's request.
    $('stop-form').submit();
  }
});
$('start').addEventListener('click', async () => {
  try {
    $('message').textContent = '';
    showStatus(await api(`${base}/start`, { method: 'POST', body: { reset: $('reset').checked } }));
  } catch (e) {
    $('message').textContent = e.message;
  }
});

api(base).then(showStatus).catch((e) => { $('message').textContent = e.message; });
connect();
redraw();
