// The justask asking page: start an episode, answer the agent's questions on the asking
// snapshot (click a marker, press its number, stop here, I don't know), look around, and see
// the episode's summary. Talks to the JSON API of `justask serve` (docs/SERVE.md).
'use strict';

const $ = (id) => document.getElementById(id);
let current = null;      // the session state shown
let shownAt = 0;         // when the current question's snapshot appeared (performance.now())
let busy = false;
const pano = { img: null, offset: 0, dragX: null, startOffset: 0, heading: 0 };

function setStatus(text) { $('status').textContent = text || ''; }

async function api(method, path, body) {
  const init = { method, headers: {}, credentials: 'same-origin' };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  const res = await fetch(path, init);
  const data = await res.json().catch(() => ({ error: 'no JSON in the reply' }));
  if (!res.ok) throw new Error((data.field ? data.field + ': ' : '') + (data.error || res.status));
  return data;
}

function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

async function loadEpisodes() {
  const data = await api('GET', '/api/episodes');
  const sel = $('episode');
  sel.textContent = '';
  for (const e of data.episodes) {
    const words = e.instruction.split(/\s+/).slice(0, 9).join(' ');
    sel.appendChild(el('option', { value: e.id }, e.id + ' (' + e.scan + '): ' + words + '...'));
  }
}

async function loadSessions() {
  const data = await api('GET', '/api/sessions');
  const box = $('sessions');
  box.textContent = '';
  if (!data.sessions.length) return;
  box.appendChild(el('h2', {}, 'Sessions'));
  for (const s of data.sessions) {
    const a = el('a', { href: '#session=' + s.id, class: 'session-link', 'data-session': s.id },
      s.episode + ' / ' + s.policy + ' (' + s.status + ', ' + s.answers + ' answers)');
    a.addEventListener('click', (ev) => { ev.preventDefault(); openSession(s.id); });
    box.appendChild(a);
  }
}

async function openSession(id) {
  setStatus('loading session ' + id + '...');
  try {
    show(await api('GET', '/api/sessions/' + encodeURIComponent(id)));
  } catch (err) {
    setStatus(err.message);
  }
}

async function start() {
  const policy = $('policy').value;
  const body = { episode: $('episode').value, policy };
  if (policy === 'mc') body.epsilon = Number($('epsilon').value);
  setStatus('starting...');
  try {
    show(await api('POST', '/api/sessions', body));
  } catch (err) {
    setStatus(err.message);
  }
}

function show(state) {
  current = state;
  window.justaskState = state;
  history.replaceState(null, '', '/#session=' + state.id);
  $('start').classList.add('hidden');
  $('episode-view').classList.remove('hidden');
  $('instruction').textContent = state.instruction;
  $('asking').classList.toggle('hidden', state.status !== 'asking');
  $('summary').classList.toggle('hidden', state.status !== 'finished');
  if (state.status === 'asking') showQuestion(state);
  else if (state.status === 'finished') showSummary(state);
  else if (state.status === 'failed') setStatus('the session failed: ' + state.error);
  else setStatus(state.status);
}

function describe(c) {
  const h = Math.round(c.heading);
  const dir = h === 0 ? 'ahead' : Math.abs(h) >= 170 ? 'behind' : Math.abs(h) + '\u00b0 ' + (h > 0 ? 'right' : 'left');
  return c.label + ': ' + dir + ', ' + c.distance.toFixed(1) + ' m';
}

function showQuestion(state) {
  const q = state.question;
  const person = state.policy === 'person';
  $('question-title').textContent = person ? 'Step ' + (q.number + 1) + ': where do you go?'
    : 'Question ' + (q.number + 1) + ': the agent asks where to go';
  setStatus('');
  const img = $('snapshot');
  img.classList.add('loading');
  img.onload = () => { shownAt = performance.now(); img.classList.remove('loading'); img.dataset.question = q.number; };
  img.src = q.snapshot;
  const box = $('markers');
  box.textContent = '';
  for (const m of q.markers) {
    const b = el('button', { type: 'button', class: 'marker', id: 'marker-' + m.label, 'data-label': m.label,
      title: 'go to ' + m.label, 'aria-label': 'marker ' + m.label });
    b.style.left = (100 * m.x / q.width) + '%';
    b.style.top = (100 * m.y / q.height) + '%';
    b.style.width = b.style.height = (100 * 2.4 * m.r / q.width) + '%';
    b.addEventListener('click', () => answer(m.label, false));
    box.appendChild(b);
  }
  const list = $('candidate-buttons');
  list.textContent = '';
  for (const c of q.candidates) {
    const b = el('button', { type: 'button', class: 'candidate', 'data-label': c.label }, describe(c));
    b.addEventListener('click', () => answer(c.label, false));
    list.appendChild(b);
  }
  $('dont-know-button').classList.toggle('hidden', !q.dont_know);
  loadPanorama(q.panorama, q.heading);
}

async function answer(label, dontKnow) {
  if (busy || !current || current.status !== 'asking') return;
  const q = current.question;
  if (Number($('snapshot').dataset.question) !== q.number) return;  // not on screen yet
  busy = true;
  const seconds = Math.max(0, (performance.now() - shownAt) / 1000);
  const body = { question: q.number, seconds: Math.round(seconds * 1000) / 1000 };
  if (dontKnow) body.dont_know = true;
  else body.label = label;
  setStatus('the agent moves...');
  try {
    show(await api('POST', '/api/sessions/' + current.id + '/answer', body));
  } catch (err) {
    setStatus(err.message);
  } finally {
    busy = false;
  }
}

// ---- the look-around panorama: an equirect, dragged sideways to turn ----

function loadPanorama(url, heading) {
  $('look').classList.remove('hidden');
  $('panorama').dataset.drawn = '0';
  const img = new Image();
  img.onload = () => {
    pano.img = img;
    // The agent's heading in the middle: equirect column = heading / 2 pi * width.
    const c = $('panorama');
    pano.offset = (heading / (2 * Math.PI)) * img.width - (c.width * img.height / c.height) / 2;
    drawPanorama();
  };
  img.src = url;
}

function drawPanorama() {
  const c = $('panorama');
  const ctx = c.getContext('2d');
  const img = pano.img;
  if (!img) return;
  const srcW = c.width * img.height / c.height;  // source columns shown (same scale both ways)
  let x = ((pano.offset % img.width) + img.width) % img.width;
  ctx.fillStyle = '#000';
  ctx.fillRect(0, 0, c.width, c.height);
  let drawn = 0;
  while (drawn < srcW) {
    const w = Math.min(img.width - x, srcW - drawn);
    ctx.drawImage(img, x, 0, w, img.height, drawn * c.width / srcW, 0, w * c.width / srcW, c.height);
    drawn += w;
    x = 0;
  }
  c.dataset.drawn = '1';
}

function setupPanoramaDrag() {
  const c = $('panorama');
  c.addEventListener('pointerdown', (ev) => {
    pano.dragX = ev.clientX;
    pano.startOffset = pano.offset;
    c.classList.add('dragging');
    c.setPointerCapture(ev.pointerId);
  });
  c.addEventListener('pointermove', (ev) => {
    if (pano.dragX === null || !pano.img) return;
    const scale = (c.width * pano.img.height / c.height) / c.getBoundingClientRect().width;
    pano.offset = pano.startOffset - (ev.clientX - pano.dragX) * scale;
    drawPanorama();
  });
  const end = () => { pano.dragX = null; c.classList.remove('dragging'); };
  c.addEventListener('pointerup', end);
  c.addEventListener('pointercancel', end);
}

// ---- the summary: success, distance, map with both paths, the questions and answers ----

function svg(tag, attrs) {
  const e = document.createElementNS('http://www.w3.org/2000/svg', tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

function drawMap(map) {
  const s = $('map');
  s.textContent = '';
  const nodes = map.nodes;
  const used = nodes.filter((n) => n.included);
  const xs = used.map((n) => n.x), ys = used.map((n) => n.y);
  const minX = Math.min(...xs), maxX = Math.max(...xs), minY = Math.min(...ys), maxY = Math.max(...ys);
  const size = 480, pad = 20;
  const k = (size - 2 * pad) / Math.max(maxX - minX, maxY - minY, 1);
  const px = (n) => pad + (n.x - minX) * k;
  const py = (n) => size - pad - (n.y - minY) * k;  // +y up on the map
  for (const [a, b] of map.edges) {
    s.appendChild(svg('line', { x1: px(nodes[a]), y1: py(nodes[a]), x2: px(nodes[b]), y2: py(nodes[b]), stroke: '#555', 'stroke-width': 1 }));
  }
  for (const n of used) s.appendChild(svg('circle', { cx: px(n), cy: py(n), r: 2.5, fill: '#888' }));
  const path = (idx, color, width, dash) => {
    const pts = idx.map((i) => px(nodes[i]) + ',' + py(nodes[i])).join(' ');
    const attrs = { points: pts, fill: 'none', stroke: color, 'stroke-width': width, 'stroke-linejoin': 'round' };
    if (dash) attrs['stroke-dasharray'] = dash;
    s.appendChild(svg('polyline', attrs));
  };
  path(map.reference, '#5d5', 5);
  path(map.agent, '#f93', 3, '6 4');
  const start = nodes[map.reference[0]], goal = nodes[map.reference[map.reference.length - 1]];
  s.appendChild(svg('circle', { cx: px(start), cy: py(start), r: 6, fill: '#6cf' }));
  s.appendChild(svg('circle', { cx: px(goal), cy: py(goal), r: 7, fill: 'none', stroke: '#5d5', 'stroke-width': 3 }));
}

function showSummary(state) {
  const m = state.summary;
  setStatus('');
  $('result').textContent = m.success ? 'Success: the agent stopped near the goal' : 'Not there: the agent stopped too far away';
  $('result-detail').textContent = 'Distance to the goal ' + m.distance.toFixed(2) + ' m, path length ' +
    m.length.toFixed(1) + ' m, ' + m.steps + ' steps, ' + m.questions + ' question(s).';
  drawMap(m.map);
  const body = $('qa').querySelector('tbody');
  body.textContent = '';
  m.qa.forEach((q, i) => {
    const tr = el('tr');
    const answerText = q.dont_know ? "I don't know" : q.label === 0 ? 'stop here' : 'marker ' + q.label;
    for (const t of [i + 1, q.viewpoint.slice(0, 8), answerText, q.answer.slice(0, 8),
      q.seconds !== undefined ? q.seconds.toFixed(1) : '']) tr.appendChild(el('td', {}, String(t)));
    body.appendChild(tr);
  });
  if (state.panorama) loadPanorama(state.panorama, 0);
}

function onKey(ev) {
  if (!current || current.status !== 'asking' || ev.ctrlKey || ev.metaKey || ev.altKey) return;
  if (ev.target && ev.target.tagName === 'INPUT') return;
  const q = current.question;
  if (/^[1-9]$/.test(ev.key)) {
    const label = Number(ev.key);
    if (q.candidates.some((c) => c.label === label)) answer(label, false);
  } else if (ev.key === '0' || ev.key === 's' || ev.key === 'S') {
    answer(0, false);
  } else if ((ev.key === 'd' || ev.key === 'D') && q.dont_know) {
    answer(0, true);
  }
}

function init() {
  // The token is in the cookie now: keep it out of the address bar and the history.
  if (location.search.includes('token=')) history.replaceState(null, '', '/' + location.hash);
  $('start-button').addEventListener('click', start);
  $('stop-button').addEventListener('click', () => answer(0, false));
  $('dont-know-button').addEventListener('click', () => answer(0, true));
  $('again-button').addEventListener('click', () => {
    current = null;
    history.replaceState(null, '', '/');
    $('episode-view').classList.add('hidden');
    $('start').classList.remove('hidden');
    loadSessions().catch((err) => setStatus(err.message));
  });
  $('policy').addEventListener('change', () => $('epsilon-box').classList.toggle('hidden', $('policy').value !== 'mc'));
  $('epsilon-box').classList.toggle('hidden', $('policy').value !== 'mc');
  document.addEventListener('keydown', onKey);
  setupPanoramaDrag();
  const m = /session=([0-9a-f]{16})/.exec(location.hash);
  Promise.all([loadEpisodes(), loadSessions()])
    .then(() => (m ? openSession(m[1]) : null))
    .catch((err) => setStatus(err.message));
}

document.addEventListener('DOMContentLoaded', init);
