// d2m's web page: upload a song, follow the job, then play the dance in sync with the song. The audio
// element is the clock: every frame the dancer is posed at audio.currentTime, so pause, seek and rate
// changes move it with the music.
import { initStage, initStageControls, setJob, showVariation } from './stage.js';

const $ = (id) => document.getElementById(id);
const state = { job: null, analysis: null, variation: 1, pollTimer: null };
const setPageState = (s) => { document.body.dataset.state = s; };

function showError(message) {
  const e = $('error');
  e.textContent = message;
  e.hidden = !message;
  if (message) setPageState('failed');
}

async function fetchJson(url, options) {
  const r = await fetch(url, options);
  const body = await r.json().catch(() => ({}));
  if (!r.ok) throw new Error(body.error || `${r.status} ${r.statusText}`);
  return body;
}

// ---- the form ----------------------------------------------------------------------------------

async function initForm() {
  const [health, motions] = await Promise.all([fetchJson('/api/health'), fetchJson('/api/motions')]);
  $('formats').textContent = `Formats: ${health.formats.join(', ')}. Up to ${health.max_upload_mb} MB and ${Math.round(health.max_song_s / 60)} minutes.`;
  $('variations').max = health.max_variations;
  if (viewerOk) initStageControls(health);
  for (const m of motions) {
    const o = document.createElement('option');
    o.value = m.name;
    o.textContent = `${m.name} (${m.clips} clips, ${Math.round(m.seconds)} s)`;
    o.selected = m.default;
    $('motions').appendChild(o);
  }
  const input = $('audio-input');
  const zone = $('drop-zone');
  const chosen = () => {
    const f = input.files[0];
    $('drop-text').textContent = f ? f.name : 'Drop a song here, or click to choose one';
    $('submit').disabled = !f;
  };
  input.addEventListener('change', chosen);
  zone.addEventListener('dragover', (ev) => { ev.preventDefault(); zone.classList.add('over'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (ev) => {
    ev.preventDefault();
    zone.classList.remove('over');
    if (ev.dataTransfer.files.length) { input.files = ev.dataTransfer.files; chosen(); }
  });
  $('upload-form').addEventListener('submit', (ev) => { ev.preventDefault(); upload(); });
}

function upload() {
  const data = new FormData();
  data.append('audio', $('audio-input').files[0]);
  data.append('motions', $('motions').value);
  data.append('seed', $('seed').value);
  data.append('variations', $('variations').value);
  // Left empty, the tracker's own range.
  if ($('min-bpm').value) data.append('min_bpm', $('min-bpm').value);
  if ($('max-bpm').value) data.append('max_bpm', $('max-bpm').value);
  showError('');
  $('submit').disabled = true;
  setProgress(0, 'uploading');
  setPageState('working');
  const xhr = new XMLHttpRequest();
  xhr.open('POST', '/api/jobs');
  xhr.upload.onprogress = (ev) => { if (ev.lengthComputable) setProgress(ev.loaded / ev.total, 'uploading'); };
  xhr.onload = () => {
    $('submit').disabled = false;
    let body = {};
    try { body = JSON.parse(xhr.responseText); } catch (e) { /* not JSON */ }
    if (xhr.status !== 202) {
      $('progress').hidden = true;
      showError(body.error || `upload failed: ${xhr.status}`);
      return;
    }
    history.pushState({}, '', body.page_url);
    remember(body.id, $('audio-input').files[0].name);
    follow(body.id);
  };
  xhr.onerror = () => { $('submit').disabled = false; showError('the upload did not reach the server'); };
  xhr.send(data);
}

function setProgress(fraction, text) {
  $('progress').hidden = false;
  $('progress-bar').value = fraction;
  $('progress-text').textContent = `${text} ${Math.round(fraction * 100)} %`;
}

// ---- following a job -----------------------------------------------------------------------------

async function follow(id) {
  clearTimeout(state.pollTimer);
  let job;
  try {
    job = await fetchJson(`/api/jobs/${id}`);
  } catch (e) {
    showError(`This dance is not on the server: ${e.message}`);
    return;
  }
  if (job.state === 'queued') setProgress(0, job.queue_position ? `queued, number ${job.queue_position}` : 'queued');
  else if (job.state === 'running') setProgress(job.progress, job.stage);
  if (job.state === 'failed') {
    $('progress').hidden = true;
    showError(`The dance failed: ${job.error}`);
    return;
  }
  if (job.state !== 'done') {
    setPageState('working');
    state.pollTimer = setTimeout(() => follow(id), 400);
    return;
  }
  $('progress').hidden = true;
  await showResult(job);
}

async function showResult(job) {
  state.job = job;
  state.analysis = await fetchJson(job.files.analysis);
  $('result').hidden = false;
  $('result-title').textContent = `${job.song_name} — ${job.motions}, seed ${job.seed}`;
  $('share-link').href = job.page_url;
  $('share-link').textContent = location.origin + job.page_url;
  const audio = $('audio');
  if (!audio.src.endsWith(job.song_url)) audio.src = job.song_url;
  const buttons = $('variation-buttons');
  buttons.textContent = '';
  for (let k = 1; k <= job.variations; ++k) {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'secondary';
    b.textContent = String(k);
    b.dataset.variation = String(k);
    b.addEventListener('click', () => loadVariation(k));
    buttons.appendChild(b);
  }
  drawTimeline();
  setJob(job, state.analysis);
  await loadVariation(1);
  setPageState('ready');
}

function updateDownloads() {
  const job = state.job, k = state.variation;
  const d = $('downloads');
  d.textContent = '';
  const link = (href, text, download) => {
    const a = document.createElement('a');
    a.href = href;
    a.textContent = text;
    if (download) a.download = download;
    d.appendChild(a);
    return a;
  };
  const stem = job.song_name.replace(/\.[^.]*$/, '').replace(/[^A-Za-z0-9_-]/g, '_');
  link(job.files.dances[k - 1], `BVH (variation ${k})`, `${stem}-dance-${k}.bvh`).id = 'download-bvh';
  link(job.files.reports[k - 1], 'report JSON', `${stem}-report-${k}.json`);
  link(job.files.analysis, 'analysis JSON', `${stem}-analysis.json`);
  for (const f of job.files.figures) link(f.url, `${f.name}.png`, `${stem}-${f.name}.png`);
}

// ---- the dance on the stage (stage.js) ---------------------------------------------------------------

let viewerOk = false;

async function loadVariation(k) {
  state.variation = k;
  for (const b of $('variation-buttons').children) b.classList.toggle('active', b.dataset.variation === String(k));
  updateDownloads();
  if (!viewerOk) return;
  try {
    await showVariation(k);
  } catch (e) {
    showError(e.message);
    throw e;
  }
}

// ---- the timeline ----------------------------------------------------------------------------------

let timelineLayer = null;

function drawTimeline() {
  const a = state.analysis;
  const canvas = $('timeline');
  const w = canvas.clientWidth || 1000, h = canvas.height;
  canvas.width = w;
  const layer = document.createElement('canvas');
  layer.width = w;
  layer.height = h;
  const g = layer.getContext('2d');
  const x = (t) => (t / a.duration_s) * w;
  g.fillStyle = '#0d0f14';
  g.fillRect(0, 0, w, h);
  const hues = {};
  for (const s of a.segments) {
    if (!(s.label in hues)) hues[s.label] = (Object.keys(hues).length * 67) % 360;
    g.fillStyle = `hsla(${hues[s.label]}, 55%, 45%, 0.35)`;
    g.fillRect(x(s.start_s), 0, x(s.end_s) - x(s.start_s), 22);
    g.fillStyle = '#e8e8ee';
    g.font = '12px system-ui, sans-serif';
    g.fillText(`${s.label} ${Math.round(s.intensity_db)} dB`, x(s.start_s) + 4, 15);
  }
  const v = a.intensity_curve.values;
  if (v.length > 1) {
    const sorted = [...v].sort((p, q) => p - q);
    const lo = sorted[Math.floor(sorted.length * 0.05)], hi = sorted[sorted.length - 1];
    g.beginPath();
    g.moveTo(0, h);
    v.forEach((db, i) => g.lineTo(x(i * a.intensity_curve.hop_s), h - 4 - (h - 34) * Math.min(1, Math.max(0, (db - lo) / Math.max(1e-6, hi - lo)))));
    g.lineTo(x((v.length - 1) * a.intensity_curve.hop_s), h);
    g.closePath();
    g.fillStyle = 'rgba(255, 140, 58, 0.25)';
    g.fill();
  }
  const downbeats = new Set(a.downbeats.map((t) => t.toFixed(4)));
  let ticks = 0, bars = 0;
  for (const t of a.beats) {
    const down = downbeats.has(t.toFixed(4));
    g.fillStyle = down ? '#ffffff' : '#8a91a0';
    g.fillRect(Math.round(x(t)), down ? 24 : 40, 1, down ? 28 : 12);
    ++ticks;
    bars += down;
  }
  canvas.dataset.beats = String(ticks);
  canvas.dataset.downbeats = String(bars);
  canvas.dataset.segments = String(a.segments.length);
  timelineLayer = layer;
  canvas.onclick = (ev) => {
    const r = canvas.getBoundingClientRect();
    $('audio').currentTime = ((ev.clientX - r.left) / r.width) * a.duration_s;
  };
  drawPlayhead();
}

function drawPlayhead() {
  if (!timelineLayer || !state.analysis) return;
  const canvas = $('timeline');
  const g = canvas.getContext('2d');
  g.drawImage(timelineLayer, 0, 0);
  const px = ($('audio').currentTime / state.analysis.duration_s) * canvas.width;
  g.fillStyle = '#ff8c3a';
  g.fillRect(Math.round(px) - 1, 0, 2, canvas.height);
}

// ---- recent jobs (kept in this browser only: job ids are the only key to a dance) ------------------

function remember(id, name) {
  const list = JSON.parse(localStorage.getItem('d2m.recent') || '[]').filter((j) => j.id !== id);
  list.unshift({ id, name, at: Date.now() });
  localStorage.setItem('d2m.recent', JSON.stringify(list.slice(0, 20)));
  showRecent();
}

function showRecent() {
  const ul = $('recent');
  ul.textContent = '';
  const list = JSON.parse(localStorage.getItem('d2m.recent') || '[]');
  if (!list.length) ul.innerHTML = '<li class="hint">none yet</li>';
  for (const j of list) {
    const li = document.createElement('li');
    const a = document.createElement('a');
    a.href = `/jobs/${j.id}`;
    a.textContent = j.name;
    li.appendChild(a);
    li.append(` — ${new Date(j.at).toLocaleString()}`);
    ul.appendChild(li);
  }
}

// ---- start -------------------------------------------------------------------------------------------

window.addEventListener('resize', () => { if (state.analysis) drawTimeline(); });
window.addEventListener('popstate', () => route());

function route() {
  const m = location.pathname.match(/^\/jobs\/([0-9a-f]{32})$/);
  if (m) follow(m[1]);
}

setPageState('idle');
try {
  initStage(drawPlayhead);
  viewerOk = true;
} catch (e) {
  $('viewer-missing').hidden = false;
  $('viewer-missing').textContent = `No 3D viewer: ${e.message}`;
}
showRecent();
initForm().catch((e) => showError(`The server did not answer: ${e.message}`));
route();
