// tourgen serve's page: the map to click stops on, the preference timeline, the player with
// the drag of paper §5. Talks to the server over one WebSocket (src/serve/include/tourgen/serve/protocol.h).
// Every asset is served by tourgen itself: no network beyond this server.
'use strict';

const $ = (id) => document.getElementById(id);
// State the browser test reads (tests/serve/browser_test.py).
const S = window.tourgen = {
  connected: false, tour: null, view: null, planned: null, planError: null,
  framesReceived: 0, lastFrameBytes: 0, frameSizes: [], lastFrameN: -1, online: null,
  executed: [], saved: null, render: null, state: null, dragStartedAt: null, dragEffectMs: [], errors: [],
  steer: null, steerTrail: [],
  // The camera's height [m] in the last frame, and of the last 600 frames [n, height, the executor's
  // step and its last decision, whether that was no push] (-1, '' and false when not executing).
  cameraH: null, heights: [],
};
let ws = null, pendingFrame = null, frameUrl = null;
let stops = [], prefs = [], guideAt = null, cameraAt = null, badField = '';
let planTimer = null;

function send(m) { if (ws && ws.readyState === 1) ws.send(JSON.stringify(m)); }
function status(text, isError) {
  const el = $('status');
  el.textContent = text;
  el.className = isError ? 'error' : '';
  if (isError) S.errors.push(text);
}

// ---- connection ------------------------------------------------------------------------
function connect() {
  ws = new WebSocket('ws://' + location.host + '/ws');
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => { S.connected = true; send({type: 'hello'}); status('connected; planning the tour...'); };
  ws.onclose = () => { S.connected = false; status('the server closed the connection; reload the page to start again', true); };
  ws.onmessage = (ev) => {
    if (typeof ev.data !== 'string') return onFrameBytes(ev.data);
    const m = JSON.parse(ev.data);
    const h = handlers[m.type];
    if (h) h(m);
  };
}

const handlers = {
  tour(m) {
    // The name this page saves under by default: its own, so two tabs never save over each other.
    if (m.save_name && !$('save-name').value) $('save-name').value = m.save_name;
    setTour(m.tour);
  },
  edited(m) { setTour(m.tour); },
  map(m) {
    S.view = m.view;
    const c = $('map');
    c.width = m.view.width; c.height = m.view.height;
    $('map-img').src = m.url;
    drawMap();
  },
  planned(m) {
    S.planned = m; S.planError = null; badField = '';
    S.executed = [];
    $('seek').max = m.duration;
    const r = m.report;
    $('report').textContent =
      `guide ${r.guide.length_m.toFixed(1)} m in ${r.guide.duration_s.toFixed(1)} s through ${r.guide.stops} stops; ` +
      `camera ${r.camera.planner}: ${r.camera.steps} steps, ${r.camera.cells_visited} cells visited, cost ${r.camera.cost.toFixed(1)}` +
      `${r.camera.occluded_steps ? ', ' + r.camera.occluded_steps + ' occluded steps' : ''}${r.camera.smoothed ? ', smoothed' : ''}; ` +
      `planned in ${(r.seconds.total * 1000).toFixed(0)} ms` + (r.warnings.length ? '\nwarnings: ' + r.warnings.join('; ') : '');
    status('planned: press Play, or edit the stops and preferences');
    drawMap(); drawTimeline();
  },
  plan_error(m) {
    S.planError = m; S.planned = null; badField = m.field || '';
    status(`cannot plan (${m.status}): ${m.message}`, true);
    drawMap();
  },
  state(m) {
    if (m.steering && !(S.state && S.state.steering)) S.steerTrail = [];
    S.state = m;
    $('steer').textContent = m.steering ? 'Stop steering' : 'Steer';
    if (m.steering) status('steering: the arrow keys walk the guide (up: walk, down: back, left/right: turn)');
    else if (m.playing) status(m.online === 'none' ? 'playing' : `playing: drag on the picture (${m.online})`);
    else if (S.planned) status(m.t >= m.duration - 1e-6 ? 'the tour ended: Play starts it again' : 'paused');
    $('seek').max = m.duration;
    if (!m.playing) $('clock').textContent = m.t.toFixed(1) + ' s';
  },
  frame(m) { pendingFrame = m; },
  saved(m) {
    S.saved = m;
    $('render').disabled = false;
    $('downloads').innerHTML = '';
    addLink(m.url, m.name + '.yaml');
    status('saved ' + m.file + ' (tourgen plan can read it)');
  },
  render(m) {
    S.render = m;
    const p = $('render-progress');
    p.hidden = m.state !== 'running';
    p.max = Math.max(1, m.total); p.value = m.done;
    if (m.state === 'done') {
      for (const f of m.files) addLink(f.url, f.name);
      status('rendered: ' + m.files.map((f) => f.name).join(', '));
    } else if (m.state === 'failed') {
      status('the render failed: ' + m.message, true);
    } else {
      status(`rendering: ${m.done} / ${m.total || '?'} frames`);
    }
  },
  error(m) {
    if (m.field) badField = m.field;
    status(m.message, true);
    drawMap();
  },
};

function addLink(url, text) {
  const a = document.createElement('a');
  a.href = url; a.textContent = text; a.download = text.split('/').pop();
  $('downloads').appendChild(a);
}

function setTour(t) {
  S.tour = t;
  stops = t.stops.map((s) => ({x: s.x, z: s.z, dwell: s.dwell, label: s.label}));
  // h0 and the fifth weight (camera height levels) are not edited here but sent back as they came.
  prefs = t.preferences.map((p) => ({from: p.from, to: p.to, l0: p.l0, alpha0: p.alpha0, h0: p.h0, w: p.w.slice()}));
  $('tour-name').textContent = t.name;
  if (!$('save-name').value) $('save-name').value = t.name.replace(/[^A-Za-z0-9_-]/g, '_').slice(0, 64) || 'tour';
  $('planner').value = t.planner;
  $('online').value = t.online;
  renderPrefs(); drawMap(); drawTimeline();
}

// ---- frames ----------------------------------------------------------------------------
function onFrameBytes(buf) {
  const m = pendingFrame; pendingFrame = null;
  if (!m) return;
  S.framesReceived++;
  S.lastFrameBytes = buf.byteLength;
  S.lastFrameN = m.n;
  S.frameSizes.push(buf.byteLength);
  if (S.frameSizes.length > 50) S.frameSizes.shift();
  const url = URL.createObjectURL(new Blob([buf], {type: 'image/jpeg'}));
  $('frame').src = url;
  if (frameUrl) URL.revokeObjectURL(frameUrl);
  frameUrl = url;
  guideAt = m.guide; cameraAt = m.camera;
  showCameraHeight(m);
  $('clock').textContent = m.t.toFixed(1) + ' s';
  $('seek').value = m.t;
  $('fps').textContent = m.playing ? m.fps.toFixed(0) + ' frames/s' : '';
  if (m.online) onOnline(m.online);
  if (m.steer) {
    S.steer = m.steer;
    S.steerTrail.push([m.guide, m.camera, m.steer.in_sight]);
    if (S.steerTrail.length > 20000) S.steerTrail.shift();
    $('steer-counters').textContent =
      `steering: ${m.steer.in_sight ? 'guide in sight' : 'GUIDE LOST'}; lost ${m.steer.lost_moments} times, ` +
      `${(m.steer.lost_steps * 0.1).toFixed(1)} s in all, longest ${m.steer.longest_lost_s.toFixed(1)} s; ` +
      `camera step ${m.steer.step_us.toFixed(0)} µs (max ${m.steer.step_us_max.toFixed(0)})`;
    const r = $('refusal');
    r.hidden = m.steer.in_sight;
    r.textContent = 'guide out of sight';
  }
  drawMap();
}

// The camera's height in the frame, with camera height levels (what a Shift-drag changes).
function showCameraHeight(m) {
  const levels = S.tour && S.tour.camera.height_levels;
  if (typeof m.camera_h !== 'number') return;
  S.cameraH = m.camera_h;
  const o = m.online;
  S.heights.push([m.n, m.camera_h, o ? o.step : -1, o ? o.last : '', o ? o.last_zero : false]);
  if (S.heights.length > 600) S.heights.shift();
  if (!levels) { $('camera-height').textContent = ''; return; }
  const n = Math.round((levels.max - levels.min) / levels.step) + 1;
  const k = Math.round((m.camera_h - levels.min) / levels.step) + 1;
  const at = Math.abs(levels.min + (k - 1) * levels.step - m.camera_h) < 1e-3 ? `, level ${k} of ${n}` : '';
  $('camera-height').textContent = `camera height ${m.camera_h.toFixed(2)} m${at} (${levels.min}..${levels.max} m)`;
}

function onOnline(o) {
  const before = S.online;
  S.online = o;
  for (const p of o.executed) S.executed.push(p);
  // A drag's effect: from a drag's first message to the first frame whose executor counted
  // a push since (the browser test's measure of the 150 ms goal).
  if (before && o.pushes > before.pushes && S.dragStartedAt !== null) {
    S.dragEffectMs.push(performance.now() - S.dragStartedAt);
    S.dragStartedAt = null;
  }
  $('online-counters').textContent =
    `${o.mode}: step ${o.step}, pushes ${o.pushes}, accepted ${o.accepted}, refused ${o.refused} ` +
    `(collision ${o.collision}, no way back ${o.no_return}, speed ${o.speed}, out of range ${o.out_of_range}); last ${o.last}, ${o.micros.toFixed(0)} µs`;
  const r = $('refusal');
  if (o.last !== 'accepted' && !o.last_zero) { r.hidden = false; r.textContent = 'refused: ' + o.last; } else { r.hidden = true; }
}

// ---- the map ---------------------------------------------------------------------------
function toPx(x, z) { const v = S.view; return [v.left + (x - v.u0) * v.scale, v.top + (v.v_top + z) * v.scale]; }
function toWorld(px, py) { const v = S.view; return [(px - v.left) / v.scale + v.u0, (py - v.top) / v.scale - v.v_top]; }

function drawPath(ctx, pts, colour, width, dash) {
  if (!pts || pts.length < 2) return;
  ctx.beginPath();
  ctx.setLineDash(dash || []);
  ctx.strokeStyle = colour; ctx.lineWidth = width;
  pts.forEach((p, k) => { const [x, y] = toPx(p[0], p[1]); if (k) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
  ctx.stroke();
  ctx.setLineDash([]);
}

function drawMap() {
  const c = $('map');
  if (!S.view) return;
  const ctx = c.getContext('2d');
  ctx.clearRect(0, 0, c.width, c.height);
  const P = S.planned;
  if (P) {
    ctx.globalAlpha = 0.5;
    for (const [a, b] of P.sight) drawPath(ctx, [a, b], '#e0a000', 1);
    ctx.globalAlpha = 1;
    drawPath(ctx, P.guide, '#c0392b', 2.5);
    drawPath(ctx, P.camera, '#2e86c1', 1.5, S.executed.length ? [5, 4] : []);
  }
  drawPath(ctx, S.executed, '#1e8449', 2.5);
  if (S.steerTrail.length > 1) {  // the steered walk, and the camera red where it lost sight
    drawPath(ctx, S.steerTrail.map((s) => s[0]), '#8e44ad', 2);
    for (let k = 1; k < S.steerTrail.length; k++)
      drawPath(ctx, [S.steerTrail[k - 1][1], S.steerTrail[k][1]], S.steerTrail[k][2] ? '#1e8449' : '#e00', S.steerTrail[k][2] ? 1.5 : 3);
  }
  if (S.tour) {  // the start
    const [x, y] = toPx(S.tour.start.x, S.tour.start.z);
    ctx.fillStyle = '#333'; ctx.fillRect(x - 5, y - 5, 10, 10);
  }
  stops.forEach((s, k) => {
    const [x, y] = toPx(s.x, s.z);
    const bad = badField === `stops[${k}]`;
    ctx.beginPath(); ctx.arc(x, y, 10, 0, 2 * Math.PI);
    ctx.fillStyle = bad ? '#e74c3c' : '#fff'; ctx.fill();
    ctx.lineWidth = 2; ctx.strokeStyle = bad ? '#900' : '#c0392b'; ctx.stroke();
    ctx.fillStyle = '#000'; ctx.font = 'bold 11px sans-serif'; ctx.textAlign = 'center'; ctx.textBaseline = 'middle';
    ctx.fillText(String(k + 1), x, y);
    ctx.textAlign = 'left'; ctx.font = '12px sans-serif';
    ctx.fillText(s.label + (s.dwell ? ` (${s.dwell} s)` : ''), x + 13, y - 10);
  });
  if (guideAt) { const [x, y] = toPx(guideAt[0], guideAt[1]); ctx.beginPath(); ctx.arc(x, y, 6, 0, 2 * Math.PI); ctx.fillStyle = '#c0392b'; ctx.fill(); }
  if (cameraAt) {
    const [x, y] = toPx(cameraAt[0], cameraAt[1]);
    ctx.beginPath(); ctx.arc(x, y, 5, 0, 2 * Math.PI); ctx.fillStyle = '#2e86c1'; ctx.fill();
    if (guideAt) { const [gx, gy] = toPx(guideAt[0], guideAt[1]); ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(gx, gy); ctx.strokeStyle = '#2e86c1'; ctx.lineWidth = 1; ctx.stroke(); }
  }
}

function mapPoint(ev) {
  const c = $('map'), r = c.getBoundingClientRect();
  return [(ev.clientX - r.left) * c.width / r.width, (ev.clientY - r.top) * c.height / r.height];
}
function stopAt(px, py) {
  for (let k = stops.length - 1; k >= 0; k--) {
    const [x, y] = toPx(stops[k].x, stops[k].z);
    if (Math.hypot(px - x, py - y) <= 12) return k;
  }
  return -1;
}

let grab = null;  // {k, moved, x0, y0}; k = -2: the start
$('map').addEventListener('mousedown', (ev) => {
  if (!S.view) return;
  const [px, py] = mapPoint(ev);
  let k = stopAt(px, py);
  if (k < 0 && S.tour) {
    const [sx, sy] = toPx(S.tour.start.x, S.tour.start.z);
    if (Math.abs(px - sx) <= 7 && Math.abs(py - sy) <= 7) k = -2;
  }
  grab = {k, moved: false, x0: px, y0: py};
  ev.preventDefault();
});
$('map').addEventListener('mousemove', (ev) => {
  if (!grab || grab.k === -1) return;
  const [px, py] = mapPoint(ev);
  if (Math.hypot(px - grab.x0, py - grab.y0) > 3) grab.moved = true;
  if (grab.moved) {
    const [x, z] = toWorld(px, py);
    const p = grab.k === -2 ? S.tour.start : stops[grab.k];
    p.x = round2(x); p.z = round2(z);
    drawMap();
  }
});
window.addEventListener('mouseup', (ev) => {
  if (!grab) return;
  const g = grab; grab = null;
  if (ev.target !== $('map') && !g.moved) return;
  if (g.k === -2) return g.moved ? editAndPlan() : undefined;
  if (g.k >= 0 && g.moved) return editAndPlan();
  if (g.k >= 0) return openStopMenu(g.k, ev);
  if (stops.length >= 64) return status('at most 64 stops', true);
  const [px, py] = mapPoint(ev);
  const [x, z] = toWorld(px, py);
  stops.push({x: round2(x), z: round2(z), dwell: 0, label: 'Stop ' + (stops.length + 1)});
  editAndPlan();
});
function round2(v) { return Math.round(v * 100) / 100; }

let menuStop = -1;
function openStopMenu(k, ev) {
  menuStop = k;
  const m = $('stop-menu'), box = $('map-panel').getBoundingClientRect();
  $('stop-menu-title').textContent = `Stop ${k + 1}`;
  $('stop-label').value = stops[k].label;
  $('stop-dwell').value = stops[k].dwell;
  m.style.left = (ev.clientX - box.left + 12) + 'px';
  m.style.top = (ev.clientY - box.top + 12) + 'px';
  m.hidden = false;
}
$('stop-close').onclick = () => { $('stop-menu').hidden = true; };
$('stop-apply').onclick = () => {
  const k = menuStop;
  if (k < 0 || k >= stops.length) return;
  stops[k].label = $('stop-label').value;
  const d = Number($('stop-dwell').value);
  stops[k].dwell = Number.isFinite(d) ? d : 0;
  $('stop-menu').hidden = true;
  editAndPlan();
};
$('stop-remove').onclick = () => {
  const k = menuStop;
  $('stop-menu').hidden = true;
  if (k < 0 || k >= stops.length) return;
  if (stops.length === 1) return status('a tour needs at least one stop', true);
  stops.splice(k, 1);
  editAndPlan();
};

// ---- preferences -----------------------------------------------------------------------
function renderPrefs() {
  const body = $('prefs').tBodies[0];
  body.innerHTML = '';
  prefs.forEach((p, k) => {
    const tr = document.createElement('tr');
    const cell = (value, set) => {
      const td = document.createElement('td'), i = document.createElement('input');
      i.type = 'number'; i.step = 'any'; i.value = value;
      i.onchange = () => { set(Number(i.value)); editAndPlan(300); };
      td.appendChild(i); tr.appendChild(td);
    };
    cell(p.from, (v) => { p.from = v; }); cell(p.to, (v) => { p.to = v; });
    cell(p.l0, (v) => { p.l0 = v; }); cell(p.alpha0, (v) => { p.alpha0 = v; });
    for (let i = 0; i < 4; i++) cell(p.w[i], (v) => { p.w[i] = v; });
    const td = document.createElement('td'), b = document.createElement('button');
    b.textContent = '×'; b.title = 'remove this window';
    b.onclick = () => { prefs.splice(k, 1); renderPrefs(); editAndPlan(); };
    td.appendChild(b); tr.appendChild(td);
    if (badField.startsWith(`preferences[${k}]`)) tr.style.background = '#fcc';
    body.appendChild(tr);
  });
}
$('pref-add').onclick = () => {
  const end = S.planned ? S.planned.duration : 60;
  const from = prefs.length ? Math.min(prefs[prefs.length - 1].to, end) : 0;
  const levels = S.tour && S.tour.camera.height_levels;
  prefs.push({from, to: Math.max(from + 1, Math.min(end, from + 20)), l0: S.tour ? S.tour.camera.l_neutral : 3, alpha0: 0,
              h0: levels ? levels.neutral : undefined, w: levels ? [1, 1, 1, 1, 1] : [1, 1, 1, 1]});
  renderPrefs(); editAndPlan();
};
function drawTimeline() {
  const c = $('timeline');
  c.width = c.clientWidth || 600;
  const ctx = c.getContext('2d');
  ctx.clearRect(0, 0, c.width, c.height);
  const end = S.planned ? S.planned.duration : Math.max(60, ...prefs.map((p) => p.to));
  const x = (t) => 4 + (c.width - 8) * t / end;
  ctx.fillStyle = '#eee'; ctx.fillRect(x(0), 8, x(end) - x(0), 20);
  if (S.planned) for (const s of S.planned.stops) {
    if (s.arrival < 0) continue;
    ctx.fillStyle = '#c0392b55'; ctx.fillRect(x(s.arrival), 8, Math.max(2, x(s.departure) - x(s.arrival)), 20);
  }
  prefs.forEach((p, k) => {
    ctx.fillStyle = badField.startsWith(`preferences[${k}]`) ? '#e74c3c' : '#2e86c1aa';
    ctx.fillRect(x(p.from), 12, x(Math.min(p.to, end)) - x(p.from), 12);
    ctx.fillStyle = '#000'; ctx.font = '11px sans-serif';
    ctx.fillText(`${k + 1}: l0 ${p.l0} α0 ${p.alpha0}`, x(p.from) + 2, 40);
  });
}

// The windows' ends are dragged on the timeline (0.5 s steps); the table holds every value.
let edge = null;  // {k, end: 'from' | 'to'}
function timelineT(ev) {
  const c = $('timeline'), r = c.getBoundingClientRect();
  const end = S.planned ? S.planned.duration : Math.max(60, ...prefs.map((p) => p.to));
  return {t: ((ev.clientX - r.left) * c.width / r.width - 4) / (c.width - 8) * end, pxPerS: (c.width - 8) / end * r.width / c.width};
}
$('timeline').addEventListener('mousedown', (ev) => {
  const {t, pxPerS} = timelineT(ev);
  let best = 6 / pxPerS;
  edge = null;
  prefs.forEach((p, k) => {
    for (const end of ['from', 'to']) if (Math.abs(p[end] - t) < best) { best = Math.abs(p[end] - t); edge = {k, end}; }
  });
  ev.preventDefault();
});
window.addEventListener('mousemove', (ev) => {
  if (!edge) return;
  const p = prefs[edge.k];
  let t = Math.max(0, Math.round(timelineT(ev).t * 2) / 2);
  if (edge.end === 'from') t = Math.min(t, p.to - 0.5); else t = Math.max(t, p.from + 0.5);
  p[edge.end] = t;
  drawTimeline();
});
window.addEventListener('mouseup', () => { if (edge) { edge = null; renderPrefs(); editAndPlan(); } });

// ---- editing and planning --------------------------------------------------------------
function editMessage() {
  return {type: 'edit', stops: stops.map((s) => ({x: s.x, z: s.z, dwell: s.dwell, label: s.label})),
          start: S.tour ? {x: S.tour.start.x, z: S.tour.start.z} : undefined,
          preferences: prefs.map((p) => ({from: p.from, to: p.to, l0: p.l0, alpha0: p.alpha0, h0: p.h0, w: p.w})),
          planner: $('planner').value, online: $('online').value};
}
// Map edits plan at once; typing in the preference table waits for a pause.
function editAndPlan(delay_ms) {
  drawMap(); drawTimeline();
  clearTimeout(planTimer);
  const go = () => { send(editMessage()); send({type: 'plan'}); status('planning...'); };
  if (delay_ms) planTimer = setTimeout(go, delay_ms); else go();
}
$('plan').onclick = () => { send(editMessage()); send({type: 'plan'}); status('planning...'); };
$('planner').onchange = () => editAndPlan();
$('online').onchange = () => { send({type: 'edit', online: $('online').value}); S.executed = []; drawMap(); };

// ---- playing and dragging --------------------------------------------------------------
$('play').onclick = () => send({type: 'play', speed: Number($('speed').value)});
$('pause').onclick = () => send({type: 'pause'});
$('speed').onchange = () => send({type: 'speed', value: Number($('speed').value)});
$('seek').oninput = () => send({type: 'seek', t: Number($('seek').value)});

let drag = null, lastDragSend = 0;
const pic = $('picture-box');
pic.addEventListener('mousedown', (ev) => { drag = {x0: ev.clientX, y0: ev.clientY, sent: false, dx: 0, dy: 0}; ev.preventDefault(); });
window.addEventListener('mousemove', (ev) => {
  if (!drag) return;
  const r = pic.getBoundingClientRect();
  const dx = Math.max(-1, Math.min(1, (ev.clientX - drag.x0) / r.width));
  const dy = Math.max(-1, Math.min(1, (ev.clientY - drag.y0) / r.height));
  drag.dx = dx; drag.dy = dy;
  const now = performance.now();
  if (now - lastDragSend < 30) return;
  lastDragSend = now;
  // Timed from the first message that pushes (beyond the server's dead zone of 0.02).
  const pushes = Math.abs(dx) > 0.02 || Math.abs(dy) > 0.02;
  if (!drag.sent && pushes && S.state && S.state.playing && S.state.online !== 'none') S.dragStartedAt = now;
  if (pushes) drag.sent = true;
  // Shift held: the vertical offset pushes the camera's height (camera height levels), not alpha.
  send(ev.shiftKey ? {type: 'drag', dx, dy, height: true} : {type: 'drag', dx, dy});
});
window.addEventListener('mouseup', () => { if (drag) { drag = null; send({type: 'drag_end'}); } });
// Shift pressed or let go while the mouse is held still: the same offset, now height or alpha.
function onShift(ev) {
  if (ev.key !== 'Shift' || !drag) return;
  send(ev.type === 'keydown' ? {type: 'drag', dx: drag.dx, dy: drag.dy, height: true} : {type: 'drag', dx: drag.dx, dy: drag.dy});
}
window.addEventListener('keydown', onShift);
window.addEventListener('keyup', onShift);

// ---- steering: the arrow keys walk the guide ------------------------------------------
const keys = {ArrowUp: false, ArrowDown: false, ArrowLeft: false, ArrowRight: false};
let keyState = '';
function sendKeys() {
  const forward = (keys.ArrowUp ? 1 : 0) - (keys.ArrowDown ? 1 : 0), turn = (keys.ArrowLeft ? 1 : 0) - (keys.ArrowRight ? 1 : 0);
  const k = forward + ',' + turn;
  if (k !== keyState) { keyState = k; send({type: 'key', forward, turn}); }
}
function onKey(ev, down) {
  if (!(ev.key in keys) || !(S.state && S.state.steering)) return;
  if (ev.target && ev.target.tagName === 'INPUT') return;
  keys[ev.key] = down; sendKeys(); ev.preventDefault();
}
window.addEventListener('keydown', (ev) => onKey(ev, true));
window.addEventListener('keyup', (ev) => onKey(ev, false));
$('steer').onclick = () => {
  const on = !(S.state && S.state.steering);
  for (const k in keys) keys[k] = false;
  keyState = '';
  send({type: 'steer', on});
  $('steer').blur();
};

// ---- saving and rendering --------------------------------------------------------------
$('save').onclick = () => {
  const name = $('save-name').value.trim();
  if (!/^[A-Za-z0-9_-]{1,64}$/.test(name)) return status('a tour name is 1..64 letters, digits, _ or -', true);
  send(editMessage());
  send({type: 'save', name});
};
// The video is rendered from the tour as saved: saved again first, so it is the tour on the page.
$('render').onclick = () => {
  const name = $('save-name').value.trim();
  if (!/^[A-Za-z0-9_-]{1,64}$/.test(name)) return status('a tour name is 1..64 letters, digits, _ or -', true);
  send(editMessage());
  send({type: 'save', name});
  send({type: 'render'});
};

window.addEventListener('resize', drawTimeline);
connect();
