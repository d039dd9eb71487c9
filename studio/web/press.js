// The press dashboard: live plots from server-sent events, state, faults in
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

function plot(canvas, column, color) {
  const ctx = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  ctx.clearRect(0, 0, w, h);
  ctx.strokeStyle = '#333a44';
  ctx.lineWidth = 1;
  for (let k = 1; k < 4; ++k) {
    ctx.beginPath();
    ctx.moveTo(0, (h * k) / 4);
    ctx.lineTo(w, (h * k) / 4);
    ctx.stroke();
  }
  if (rows.length < 2) return;
  const t0 = rows[0][0], t1 = rows[rows.length - 1][0];
  let lo = Infinity, hi = -Infinity;
  for (const r of rows) { lo = Math.min(lo, r[column]); hi = Math.max(hi, r[column]); }
  if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
  const step = Math.max(1, Math.floor(rows.length / w));  // at most one point per pixel
  ctx.strokeStyle = color;
  ctx.lineWidth = 2;
  ctx.beginPath();
  for (let i = 0; i < rows.length; i += step) {
    const x = ((rows[i][0] - t0) / Math.max(1e-9, t1 - t0)) * (w - 10) + 5;
    const y = h - 8 - ((rows[i][column] - lo) / (hi - lo)) * (h - 16);
    if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
  }
  ctx.stroke();
  ctx.fillStyle = '#aab';
  ctx.font = '12px system-ui';
  ctx.fillText(`${hi.toFixed(2)}`, 6, 14);
  ctx.fillText(`${lo.toFixed(2)}  (t ${t0.toFixed(1)}–${t1.toFixed(1)} s)`, 6, h - 4);
}

function redraw() {
  plot($('plot-pressure'), 1, '#5ab0ff');
  plot($('plot-height'), 2, '#f08a3c');
  plot($('plot-volume'), 3, '#6fd08a');
  $('samples-count').textContent = rows.length;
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
    if (data.rows.length) redraw();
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
