// The fringe page: the deflectometry frames of PIECE/rig/rig.json, full screen
// and pixel for pixel (one image pixel per physical screen pixel), stepped by
// hand or run with a settle time per frame. The frames are the server's PNGs
// (rendered by the deflect module); this page only places and times them.
import { api, pieceFromPath, tokenQuery } from '/static/api.js';

const piece = pieceFromPath();
const base = `/api/pieces/${encodeURIComponent(piece)}`;
const $ = (id) => document.getElementById(id);
const canvas = $('frame-canvas');
const context = canvas.getContext('2d', { alpha: false });
const settleKey = 'anamorph.fringes.settle_ms';

let listing = null;     // GET /fringes
let sequence = null;    // one of listing.sequences
let index = 0;          // the current frame of `sequence`
let bitmaps = new Map();  // frame index -> Promise<ImageBitmap>, the current and the next ones
let runs = 0;           // runs started so far
let run = 0;            // the number of the run going on; 0: none
let hiddenByUser = false;
let note = '';          // a line for the overlay: a refusal, an error, the end of a run

function message(text) {
  $('message').textContent = text || '';
}

// ---- Sizes: the rig's screen against this display, in physical pixels.

function physical(cssPixels) {
  return Math.round(cssPixels * (window.devicePixelRatio || 1));
}

// What stands between the frames and a pixel-for-pixel picture, in words.
function sizeWarnings(showing) {
  if (!listing) return [];
  const w = listing.screen.width_px, h = listing.screen.height_px;
  const rig = `the rig's screen is ${w} × ${h} (rig.json screen.width_px × height_px)`;
  const dpr = window.devicePixelRatio || 1;
  const warnings = [];
  const sw = physical(screen.width), sh = physical(screen.height);
  if (sw !== w || sh !== h) {
    warnings.push(`This display is ${sw} × ${sh} physical pixels (${screen.width} × ${screen.height} at devicePixelRatio ${dpr}), ` +
                  `but ${rig}: the frames cannot fill it pixel for pixel. Show them on the rig's monitor, or correct rig.json.`);
  }
  const vw = physical(window.innerWidth), vh = physical(window.innerHeight);
  if (showing && (vw !== w || vh !== h)) {
    const cut = vw < w || vh < h ? 'part of each frame is cut off' : 'a black border is left';
    warnings.push(`The window shows ${vw} × ${vh} physical pixels, but ${rig}: ${cut}. ` +
                  'Use full screen (F11 if it was refused) with the browser zoom at 100 %.');
  }
  return warnings;
}

function showSizeWarnings() {
  const setup = sizeWarnings(false);
  $('size-warning').hidden = setup.length === 0;
  $('size-warning').textContent = setup.join('\n');
  updateOverlay();
}

// One canvas pixel per physical pixel: the canvas holds the frame at its own
// size, and its CSS size is that divided by devicePixelRatio. Placed at the
// window's corner, which in full screen is the screen's pixel (0, 0).
function place() {
  if (!listing) return;
  const w = listing.screen.width_px, h = listing.screen.height_px;
  if (canvas.width !== w || canvas.height !== h) {  // resizing would clear the frame
    canvas.width = w;
    canvas.height = h;
  }
  const dpr = window.devicePixelRatio || 1;
  canvas.style.width = `${w / dpr}px`;
  canvas.style.height = `${h / dpr}px`;
  context.imageSmoothingEnabled = false;
}

// devicePixelRatio changes with the browser zoom and when the window moves to
// another monitor; a media query on the current ratio says when.
function watchPixelRatio() {
  const query = matchMedia(`(resolution: ${window.devicePixelRatio || 1}dppx)`);
  query.addEventListener('change', () => {
    place();
    showSizeWarnings();
    watchPixelRatio();
  }, { once: true });
}

// ---- Frames.

function frameUrl(i) {
  const name = encodeURIComponent(sequence.frames[i]);
  return `${base}/fringes/${encodeURIComponent(sequence.name)}/${name}.png${tokenQuery}`;
}

async function loadBitmap(i) {
  const res = await fetch(frameUrl(i));
  if (!res.ok) {
    const type = res.headers.get('Content-Type') || '';
    const text = type.startsWith('application/json') ? (await res.json()).error : `HTTP ${res.status}`;
    throw new Error(`frame ${sequence.frames[i]}: ${text}`);
  }
  // The code values as they are: no colour management, no premultiplication.
  return createImageBitmap(await res.blob(), { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
}

function bitmap(i) {
  if (!bitmaps.has(i)) {
    const loading = loadBitmap(i);
    loading.catch(() => bitmaps.delete(i));  // asked again next time
    bitmaps.set(i, loading);
  }
  return bitmaps.get(i);
}

// Keeps the current frame, the one before and the next two (a 4K frame is 33 MB decoded).
function prefetchAround(i) {
  for (const [k, loading] of bitmaps) {
    if (k < i - 1 || k > i + 2) {
      bitmaps.delete(k);
      loading.then((b) => b.close(), () => {});
    }
  }
  for (const k of [i + 1, i + 2]) if (k < sequence.frames.length) bitmap(k).catch(() => {});
}

// Resolves once the drawn frame has reached the screen (the frame after the next paint).
const painted = () => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done)));

async function showFrame(i) {
  index = i;
  canvas.dataset.shown = '';
  updateOverlay();
  const b = await bitmap(i);
  if (index !== i) return false;  // stepped on meanwhile
  context.drawImage(b, 0, 0);
  canvas.dataset.sequence = sequence.name;
  canvas.dataset.index = String(i);
  prefetchAround(i);
  await painted();
  if (index !== i) return false;
  canvas.dataset.shown = sequence.frames[i];
  updateOverlay();
  return true;
}

async function go(i) {
  const clamped = Math.max(0, Math.min(sequence.frames.length - 1, i));
  try {
    await showFrame(clamped);
  } catch (e) {
    note = e.message;
    updateOverlay();
  }
}

// ---- The overlay: the frame's name, hidden while a frame is photographed.

function updateOverlay() {
  const overlay = $('frame-overlay');
  const stageShown = !$('stage').hidden;
  overlay.hidden = !stageShown || run !== 0 || hiddenByUser;
  document.title = sequence ? `${sequence.frames[index]} — anamorph fringes` : 'anamorph studio — fringes';
  if (!sequence || overlay.hidden) return;
  const name = sequence.frames[index];
  const lines = [`${sequence.name} ${index + 1} / ${sequence.frames.length} · ${name} → ${sequence.photos}/${name}.png`];
  if (canvas.dataset.shown !== name) lines.push('loading…');
  if (note) lines.push(note);
  lines.push(...sizeWarnings(true));
  lines.push('→ next · ← previous · Enter: run from here · H: hide this · Esc: back');
  overlay.textContent = lines.join('\n');
  overlay.classList.toggle('warn', lines.length > 2);
}

// ---- Runs: every frame from the current one, each for the settle time.

function settleMs() {
  const value = Number($('settle-ms').value);
  if (!(value >= 20 && value <= 600000)) throw new Error('settle time: give 20 to 600000 ms');
  return value;
}

const sleep = (ms) => new Promise((done) => setTimeout(done, ms));

async function runFrom(start) {
  let settle;
  try {
    settle = settleMs();
  } catch (e) {
    note = e.message;
    updateOverlay();
    return;
  }
  const mine = ++runs;
  run = mine;
  $('stage').dataset.run = 'running';
  updateOverlay();
  let done = 0;
  try {
    for (let i = start; i < sequence.frames.length; ++i) {
      if (run !== mine || !(await showFrame(i)) || run !== mine) return;
      await sleep(settle);  // counted from the frame on the screen
      if (run !== mine) return;
      ++done;
    }
  } catch (e) {
    if (run === mine) note = e.message;
  } finally {
    if (run === mine) {
      run = 0;
      $('stage').dataset.run = 'done';
      if (!note) note = `run done: ${done} frames, ${settle} ms each`;
      updateOverlay();
    }
  }
}

function stopRun() {
  if (run === 0) return;
  run = 0;
  $('stage').dataset.run = 'stopped';
  note = `run stopped at ${sequence.frames[index]}`;
}

// ---- Showing and leaving.

async function enterStage(thenRun) {
  note = '';
  $('setup').hidden = true;
  $('stage').hidden = false;
  $('stage').dataset.run = '';
  place();
  try {
    await $('stage').requestFullscreen({ navigationUI: 'hide' });
  } catch (e) {
    note = `full screen was refused (${e.message}): press F11`;
  }
  place();
  showSizeWarnings();
  if (thenRun) runFrom(index);
  else go(index);
}

function leaveStage() {
  stopRun();
  $('stage').hidden = true;
  $('setup').hidden = false;
  if (document.fullscreenElement) document.exitFullscreen().catch(() => {});
  showList();
  showSizeWarnings();
}

document.addEventListener('fullscreenchange', () => {
  if (!document.fullscreenElement && !$('stage').hidden) leaveStage();  // Esc in full screen
  else {
    place();
    showSizeWarnings();
  }
});

document.addEventListener('keydown', (e) => {
  if ($('stage').hidden) return;
  const key = e.key;
  if (run !== 0) {  // any key stops a run
    e.preventDefault();
    stopRun();
    if (key === 'Escape') leaveStage();
    else updateOverlay();
    return;
  }
  const steps = { ArrowRight: 1, PageDown: 1, ' ': 1, ArrowLeft: -1, PageUp: -1, Backspace: -1 };
  if (key in steps) go(index + steps[key]);
  else if (key === 'Home') go(0);
  else if (key === 'End') go(sequence.frames.length - 1);
  else if (key === 'Enter') runFrom(index);
  else if (key === 'h' || key === 'H') {
    hiddenByUser = !hiddenByUser;
    updateOverlay();
  } else if (key === 'Escape') leaveStage();
  else return;
  e.preventDefault();
});

$('stage').addEventListener('click', () => {
  if (run !== 0) {
    stopRun();
    updateOverlay();
  } else go(index + 1);
});
$('stage').addEventListener('contextmenu', (e) => {
  e.preventDefault();
  if (run !== 0) {
    stopRun();
    updateOverlay();
  } else go(index - 1);
});

// ---- The set-up view.

function chooseSequence(i) {
  for (const loading of bitmaps.values()) loading.then((b) => b.close(), () => {});
  bitmaps = new Map();
  sequence = listing.sequences[i];
  index = 0;
  $('sequence-note').textContent = sequence.note;
  showList();
}

function showList() {
  const list = $('frame-list');
  list.replaceChildren();
  sequence.frames.forEach((name, i) => {
    const item = document.createElement('li');
    item.textContent = `${name}  →  ${sequence.photos}/${name}.png`;
    item.className = i === index ? 'current' : '';
    item.addEventListener('click', () => {
      index = i;
      showList();
    });
    list.appendChild(item);
  });
}

async function init() {
  $('editor-link').href = `./${tokenQuery}`;
  $('press-link').href = `press${tokenQuery}`;
  $('title').textContent = `Fringes — ${piece}`;
  const stored = localStorage.getItem(settleKey);
  if (stored) $('settle-ms').value = stored;
  $('settle-ms').addEventListener('change', () => localStorage.setItem(settleKey, $('settle-ms').value));
  try {
    listing = await api(`${base}/fringes`);
  } catch (e) {
    $('rig-badge').textContent = e.status === 404 ? 'no rig' : 'rig refused';
    $('rig-badge').className = 'badge bad';
    if (e.status === 404) {
      $('no-rig').hidden = false;
      $('no-rig-message').textContent = e.message;
    } else {
      message(`${e.message}\nFix rig/rig.json and reload this page.`);
    }
    return;
  }
  const s = listing.screen;
  $('rig-badge').textContent = `${s.width_px} × ${s.height_px}`;
  $('rig-badge').className = 'badge ok';
  $('rig-status').textContent =
    `${listing.rig}: screen ${s.width_px} × ${s.height_px} px, pitch ${s.pitch_mm} mm ` +
    `(${(s.width_px * s.pitch_mm).toFixed(1)} × ${(s.height_px * s.pitch_mm).toFixed(1)} mm). ` +
    `This display: ${physical(screen.width)} × ${physical(screen.height)} physical pixels ` +
    `(devicePixelRatio ${window.devicePixelRatio || 1}).`;
  const select = $('sequence');
  listing.sequences.forEach((q, i) => {
    const option = document.createElement('option');
    option.value = String(i);
    option.textContent = `${q.name} (${q.frames.length} frames)`;
    select.appendChild(option);
  });
  select.addEventListener('change', () => chooseSequence(Number(select.value)));
  $('show').addEventListener('click', () => enterStage(false));
  $('start').addEventListener('click', () => enterStage(true));
  $('fringe-controls').hidden = false;
  chooseSequence(0);
  place();
  showSizeWarnings();
  window.addEventListener('resize', showSizeWarnings);
  watchPixelRatio();
}

init();
