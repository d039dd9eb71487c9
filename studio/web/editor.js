// The editor: controls -> POST preview (latest wins here too: one request in
// flight, later changes merged into the next) -> numbers, preview image, 3D.
import { api, apiBlobUrl, pieceFromPath, tokenQuery } from '/static/api.js';

const piece = pieceFromPath();
const base = `/api/pieces/${encodeURIComponent(piece)}`;
const $ = (id) => document.getElementById(id);
let view = null;          // View3D, when WebGL works
let parseMesh = null;
let state = null;         // the editor state as the server last confirmed it
let pending = null;       // changes not sent yet
let inFlight = false;
let lastSculpture = null, lastOptics = null;
let lastStereoFlags = null;  // the flags_version of the target's dots in the 3D view

function message(text, isError = true) {
  $('message').textContent = text || '';
  $('message').style.color = isError ? '#ffb4b4' : '#b4ffc8';
}

function setSaved(saved) {
  const badge = $('saved-indicator');
  badge.textContent = saved ? 'saved' : 'unsaved changes';
  badge.className = 'badge ' + (saved ? 'ok' : 'warn');
}

// Merges a change into the pending one ("optics" entries by index).
function merge(into, change) {
  const out = into ? structuredClone(into) : {};
  for (const [key, value] of Object.entries(change)) {
    if (key === 'optics') {
      out.optics = out.optics || value.map(() => null);
      value.forEach((v, i) => { if (v) out.optics[i] = { ...(out.optics[i] || {}), ...v }; });
    } else if (value && typeof value === 'object' && !Array.isArray(value)) {
      out[key] = { ...(out[key] || {}), ...value };
    } else {
      out[key] = value;
    }
  }
  return out;
}

function change(c) {
  pending = merge(pending, c);
  setSaved(false);
  if (!inFlight) send();
}

async function send() {
  if (!pending) return;
  inFlight = true;
  const body = pending;
  pending = null;
  try {
    const summary = await api(`${base}/preview`, { method: 'POST', body });
    await show(summary);
    message('');
  } catch (e) {
    message(e.message);
  } finally {
    inFlight = false;
    if (pending) send();
  }
}

function fmt(x, digits = 1) {
  return typeof x === 'number' ? x.toFixed(digits) : '–';
}

// Shown to what matters: 0.1 mm and 0.1° (δ and μ, steps of 0.01, to 0.01).
const rounded = (x, digits) => Number(Number(x).toFixed(digits));

// What each optic is traced from; a predicted dome (no scan yet) stands out.
function showOptics(optics) {
  const box = $('optics-source');
  box.innerHTML = '';
  for (const o of optics) {
    const line = document.createElement('div');
    line.className = 'source' + (o.predicted ? ' predicted' : '');
    line.textContent = `${o.name}: ${o.source}`;
    box.appendChild(line);
  }
  box.dataset.predicted = optics.filter((o) => o.predicted).length;
  optics.forEach((o, i) => {
    const legend = document.getElementById(`optic${i}-legend`);
    if (legend) legend.textContent = `Optic “${o.name}” (${o.material}${o.predicted ? ', predicted' : ''})`;
  });
}

async function show(summary) {
  state = summary.state;
  $('version').textContent = summary.version;
  $('stat-R').textContent = summary.R;
  $('stat-O').textContent = summary.O;
  $('stat-P').textContent = summary.P;
  const stereoPlacement = summary.state.placement === 'stereo';
  $('row-D').hidden = !stereoPlacement;  // D is 0 with δ/μ: not an artifact class then
  $('stat-D').textContent = summary.D;
  showStereo(summary.stereo);
  $('stat-E').textContent = fmt(summary.E, 1);  // pixels
  $('stat-mapped').textContent = `${summary.mapped} / ${summary.total}`;
  $('stat-delta').textContent = fmt(summary.delta_used, 3);
  $('stat-constraints').textContent = summary.constraints_ok ? 'ok' : summary.constraint;
  $('stat-constraints').className = 'num' + (summary.constraints_ok ? '' : ' red');
  $('stat-ms').textContent = `${Math.round(summary.seconds * 1000)} ms`;
  if (summary.optics) showOptics(summary.optics);
  const size = summary.box ? summary.box.size_mm : null;
  $('bbox-size').textContent = size ? size.map((s) => s.toFixed(1)).join(' × ') : '–';
  $('bbox-size').dataset.size = size ? JSON.stringify(size) : '';
  const blend = $('stereo-blend');
  if (blend) blend.disabled = $('stereo-blend-value').disabled = !stereoPlacement;
  const img = $('preview-img');
  const old = img.src;
  img.src = await apiBlobUrl(`${base}/preview.png?v=${summary.version}`);
  img.dataset.version = summary.version;
  if (old.startsWith('blob:')) URL.revokeObjectURL(old);
  if (view) await show3d(summary);
}

// Both eyes: how many target vertices are placed for both and how many no
// position serves, and the size the sculpture has with stereo placement
// (whatever the placement: an artist who uses δ/μ sees what stereo implies).
function showStereo(stereo) {
  const counts = $('stat-stereo'), size = $('bbox-stereo-size');
  if (!stereo || stereo.unavailable !== undefined) {
    counts.textContent = stereo ? stereo.unavailable : '–';
    size.textContent = '–';
    size.dataset.size = '';
    return;
  }
  counts.textContent = `placed ${stereo.placed} / unrealisable ${stereo.unrealisable}`;
  const s = stereo.box ? stereo.box.size_mm : null;
  size.textContent = s ? s.map((x) => x.toFixed(1)).join(' × ') : '–';
  size.dataset.size = s ? JSON.stringify(s) : '';
  document.querySelectorAll('.stereo-placed').forEach((e) => { e.style.color = stereo.colours.placed; });
  document.querySelectorAll('.stereo-unrealisable').forEach((e) => { e.style.color = stereo.colours.unrealisable; });
}

// With stereo placement, the target's vertices as dots in side_view.png's
// colours; the flags are fetched again only when both eyes were traced again
// or the target was.
async function showStereoPoints(summary, targetChanged) {
  const stereo = summary.stereo;
  const shown = summary.state.placement === 'stereo' && stereo && stereo.flags_version !== undefined;
  $('legend-stereo').hidden = !shown;
  if (!shown) {
    view.setStereoPoints(null);
    lastStereoFlags = null;
    return;
  }
  if (stereo.flags_version === lastStereoFlags && !targetChanged) return;
  const flags = new Uint8Array(await api(`${base}/stereo`));
  // A newer preview may have replaced the target meanwhile: then the next one draws them.
  lastStereoFlags = view.setStereoPoints(flags, stereo.colours) ? stereo.flags_version : null;
}

async function show3d(summary) {
  const s = summary.state;
  const meshes = [api(`${base}/mesh/deformed`)];
  const sculptureMoved = JSON.stringify(s.sculpture) !== lastSculpture;
  // Moved, or traced from another file (the scan replacing the predicted dome).
  const opticsKey = JSON.stringify([s.optics, (summary.optics || []).map((o) => o.traced)]);
  const opticsMoved = opticsKey !== lastOptics;
  if (sculptureMoved) meshes.push(api(`${base}/mesh/target`));
  const [deformed, target] = await Promise.all(meshes);
  view.setDeformed(parseMesh(deformed));
  if (target) view.setTarget(parseMesh(target));
  await showStereoPoints(summary, Boolean(target));
  if (opticsMoved) {
    const optics = await Promise.all(s.optics.map((_, k) => api(`${base}/mesh/optic-${k}`)));
    view.setOptics(optics.map(parseMesh));
  }
  lastSculpture = JSON.stringify(s.sculpture);
  lastOptics = opticsKey;
  view.setViewer(s.viewer.eye, s.viewer.look_at);
  view.setBox('bbox', summary.box, 0xf08a3c);
  view.frame();
  view.render();
}

// The viewing zone of the last sculpt (PIECE/sculpt/summary.json): the sweet
// spot to mark on the floor and the heat map of the eye positions around the
// design eye. It is the sculpt step's, not the preview's: Export sculpts again.
async function showZone() {
  const status = $('zone-status'), img = $('zone-img');
  let summary;
  try {
    summary = await api(`${base}/files/sculpt/summary.json`);
  } catch (e) {
    status.textContent = e.status === 404 ? 'not sculpted yet: Export (or anamorph sculpt PIECE) measures it' : e.message;
    status.dataset.state = 'missing';
    img.hidden = true;
    return;
  }
  const z = summary.viewing_zone;
  if (!z || !z.enabled) {
    status.textContent = 'off (viewing_zone.enabled in the installation)';
    status.dataset.state = 'off';
    img.hidden = true;
    return;
  }
  const s = z.sweet_spot;
  const right = `${z.region.points} of ${z.region.of} eye positions read right (median ≤ 1 px)`;
  status.textContent = s
    ? `sweet spot ${fmt(s.width_mm, 0)} × ${fmt(s.depth_mm, 0)} mm (width × depth), centred on the floor at ` +
      `(${s.centre_floor_mm.map((v) => fmt(v, 0)).join(', ')}) mm; ${right}`
    : `no sweet spot: the design eye itself reads wrong; ${right}`;
  status.dataset.state = s ? 'sweet' : 'none';
  status.dataset.sweetSpot = s ? JSON.stringify({ size_mm: s.size_mm, centre_floor_mm: s.centre_floor_mm }) : '';
  const old = img.src;
  img.src = await apiBlobUrl(`${base}/files/sculpt/viewing_zone.png`);
  img.hidden = false;
  if (old.startsWith('blob:')) URL.revokeObjectURL(old);
}

// One labelled slider with a number box; onInput(value) on every move.
function slider(parent, id, label, value, min, max, step, onInput) {
  const row = document.createElement('div');
  row.className = 'row';
  row.innerHTML = `<label for="${id}">${label}</label><input type="range" id="${id}"><input type="number" id="${id}-value">`;
  parent.appendChild(row);
  const range = row.children[1], number = row.children[2];
  const digits = step < 0.1 ? 2 : 1;
  Object.assign(range, { min, max, step, value });
  Object.assign(number, { step, value: rounded(value, digits) });
  range.addEventListener('input', () => { number.value = rounded(range.value, digits); onInput(Number(range.value)); });
  number.addEventListener('change', () => {
    if (!Number.isFinite(Number(number.value))) return;
    range.value = number.value;
    onInput(Number(number.value));
  });
  return { range, number, set(v) { range.value = v; number.value = rounded(v, digits); } };
}

// A labelled choice; onChange(value) when it changes.
function choice(parent, id, label, value, options, onChange) {
  const row = document.createElement('div');
  row.className = 'row';
  row.innerHTML = `<label for="${id}">${label}</label><select id="${id}"></select>`;
  parent.appendChild(row);
  const select = row.children[1];
  for (const [v, text] of options) select.add(new Option(text, v));
  select.value = value;
  select.addEventListener('change', () => onChange(select.value));
  return select;
}

function group(title, id = '') {
  const fieldset = document.createElement('fieldset');
  fieldset.innerHTML = `<legend${id ? ` id="${id}"` : ''}>${title}</legend>`;
  $('controls').appendChild(fieldset);
  return fieldset;
}

function vectorSliders(parent, prefix, label, vector, span, step, onInput) {
  const current = [...vector];
  ['x', 'y', 'z'].forEach((axis, k) => {
    slider(parent, `${prefix}-${axis}`, `${label} ${axis}`, vector[k], vector[k] - span, vector[k] + span, step, (v) => {
      current[k] = v;
      onInput([...current]);
    });
  });
}

function buildControls(info) {
  const s = info.state;
  $('controls').innerHTML = '';
  const deform = group('Deformation');
  const delta0 = s.delta === 'auto' ? 0.5 : s.delta;
  slider(deform, 'delta', 'δ', delta0, 0.02, Math.max(4, delta0 * 2), 0.01, (v) => change({ delta: v }));
  slider(deform, 'mu', 'μ', s.mu, 0.05, Math.max(3, s.mu * 2), 0.01, (v) => change({ mu: v }));
  choice(deform, 'placement', 'placement', s.placement,
         [['delta', 'δ/μ (one eye)'], ['stereo', 'stereo (both eyes)']], (v) => change({ placement: v }));
  slider(deform, 'stereo-blend', 'blend', s.stereo_blend, 0, 1, 0.01, (v) => change({ stereo_blend: v }));
  slider(deform, 'ipd', 'ipd mm', s.ipd_mm, Math.min(40, s.ipd_mm), Math.max(80, s.ipd_mm), 1, (v) => change({ ipd_mm: v }));
  const viewer = group('Viewer (eye, mm)');
  vectorSliders(viewer, 'eye', 'eye', s.viewer.eye, 1500, 5, (v) => change({ viewer: { eye: v } }));
  const sculpture = group('Sculpture (mm, degrees)');
  vectorSliders(sculpture, 'sculpture-t', 'move', s.sculpture.translate, 800, 5, (v) => change({ sculpture: { translate: v } }));
  vectorSliders(sculpture, 'sculpture-r', 'turn', s.sculpture.rotate_deg, 180, 1, (v) => change({ sculpture: { rotate_deg: v } }));
  info.optics.forEach((optic, i) => {
    const g = group(`Optic “${optic.name}” (${optic.material}${optic.predicted ? ', predicted' : ''})`, `optic${i}-legend`);
    const entry = (p) => info.optics.map((_, k) => (k === i ? p : null));
    vectorSliders(g, `optic${i}-t`, 'move', s.optics[i].translate, 500, 5, (v) => change({ optics: entry({ translate: v }) }));
    vectorSliders(g, `optic${i}-r`, 'turn', s.optics[i].rotate_deg, 180, 1, (v) => change({ optics: entry({ rotate_deg: v }) }));
  });
}

async function load() {
  const info = await api(`${base}/state`);
  $('title').textContent = `anamorph studio — ${info.piece}`;
  document.title = `${info.piece} — anamorph studio`;
  $('press-link').href = `/piece/${encodeURIComponent(piece)}/press${tokenQuery}`;
  $('fringes-link').href = `/piece/${encodeURIComponent(piece)}/fringes${tokenQuery}`;
  setSaved(info.saved);
  buildControls(info);
  showOptics(info.optics);
  if (view && info.workspace) view.setBox('workspace', info.workspace, 0x3fbf6f);
  pending = merge(pending, {});  // the first preview shows the state as it is
  send();
  showZone().catch((e) => message(e.message));
}

async function save() {
  while (inFlight || pending) await new Promise((r) => setTimeout(r, 30));
  const result = await api(`${base}/save`, { method: 'POST', body: {} });
  setSaved(true);
  message(`saved ${result.saved}`, false);
}

async function pollJob(path, onStatus) {
  for (;;) {
    const status = await api(path);
    onStatus(status);
    if (status.state !== 'running') return status;
    await new Promise((r) => setTimeout(r, 400));
  }
}

async function optimise() {
  try {
    await save();
    await api(`${base}/optimize`, { method: 'POST', body: {} });
    $('cancel-optimise').disabled = false;
    const status = await pollJob(`${base}/optimize`, (s) => {
      const last = s.progress.length ? s.progress[s.progress.length - 1] : null;
      if (last && typeof last === 'object') {
        $('optimise-progress').max = last.budget || 1;
        $('optimise-progress').value = last.evaluations || 0;
        $('optimise-status').textContent = `${s.state}: ${last.phase} iteration ${last.iteration}, E best ${fmt(last.E_best, 1)}`;
      } else {
        $('optimise-status').textContent = s.state;
      }
    });
    $('cancel-optimise').disabled = true;
    if (status.state === 'done') {
      $('optimise-status').textContent = `done: E ${fmt(status.result.E_before, 1)} → ${fmt(status.result.E_after, 1)}`;
      $('apply-optimised').disabled = false;
    } else {
      $('optimise-status').textContent = `${status.state}: ${status.error}`;
    }
  } catch (e) {
    message(e.message);
  }
}

async function exportPiece() {
  try {
    await save();
    await api(`${base}/export`, { method: 'POST', body: {} });
    const status = await pollJob(`${base}/export`, (s) => {
      const last = s.progress.length ? s.progress[s.progress.length - 1] : '';
      $('export-status').textContent = `${s.state}: ${typeof last === 'string' ? last : ''}`;
    });
    if (status.state === 'done') {
      showZone().catch((e) => message(e.message));  // the export sculpted again
      $('export-status').innerHTML = `done: <a href="${base}/files/fab/report.html${tokenQuery}" target="_blank">fab/report.html</a>`;
    } else {
      $('export-status').textContent = `${status.state}: ${status.error}`;
    }
  } catch (e) {
    message(e.message);
  }
}

async function upload(file) {
  try {
    if (file.size > 64 * 1024 * 1024) message('this file is large; the studio may refuse it (see --max-upload-mb)');
    const body = await file.arrayBuffer();
    await api(`${base}/sculpture/${encodeURIComponent(file.name)}`, { method: 'PUT', body, raw: true });
    lastSculpture = null;
    message(`sculpture ${file.name} loaded (unsaved)`, false);
    change({});
  } catch (e) {
    message(e.message);
  }
}

$('save').addEventListener('click', () => save().catch((e) => message(e.message)));
$('optimise').addEventListener('click', optimise);
$('cancel-optimise').addEventListener('click', () => api(`${base}/optimize`, { method: 'DELETE' }).catch((e) => message(e.message)));
$('apply-optimised').addEventListener('click', async () => {
  try {
    const info = await api(`${base}/optimize/apply`, { method: 'POST', body: {} });
    buildControls(info);
    setSaved(info.saved);
    change({});
  } catch (e) {
    message(e.message);
  }
});
$('export').addEventListener('click', exportPiece);
$('upload').addEventListener('change', (e) => { if (e.target.files.length) upload(e.target.files[0]); });

try {
  const module = await import('/static/view3d.js');
  parseMesh = module.parseMesh;
  view = new module.View3D($('view3d'));
} catch (e) {
  $('overlay').textContent = `3D view unavailable (${e.message}); the preview and numbers still update`;
}
load().catch((e) => message(e.message));
