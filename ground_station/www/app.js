// The ground station's page: one WebSocket to ground_station_node (protocol in
// ground_station/README.md), state drawn at most once per animation frame, plots and
// the track redrawn less often (they cost more than the numbers). No network access
// other than the node it came from: the only library (uPlot) is served from vendor/.
import uPlot from './vendor/uPlot.esm.js';

const $ = (id) => document.getElementById(id);
const PLOT_WINDOW_S = 60;      // the plots show the last minute
const PLOT_PERIOD_MS = 100;    // plots redraw at most 10 times a second (software canvas)
const TRACK_PERIOD_MS = 250;   // the track at most 4 times a second
const MAX_CONSOLE_LINES = 500;
const MAX_FRAME_LINES = 500;
const MAX_TRACK_POINTS = 20000;
const MAX_COMMAND_LENGTH = 200; // the node refuses client messages over 4 kB anyway
const RETRY_MIN_MS = 500;
const RETRY_MAX_MS = 5000;
const PROTOCOL_VERSION = 1;

// Counters and the latest messages, for the browser test and for a look from the
// developer console (`groundStation`). Nothing here drives the page.
const stats = {
  connects: 0, messages: 0, states: 0, renders: 0, badMessages: 0,
  hello: null, lastState: null, consoleLines: 0, commandResults: [], recordResults: [],
  measuredRateHz: 0, frames: { D: 0, G: 0, E: 0, L: 0 }, framesShown: 0, commandAnswers: [],
};
window.groundStation = stats;

// ---------------------------------------------------------------- formatting
const num = (v) => typeof v === 'number' && Number.isFinite(v);
const fmt = (v, digits) => (num(v) ? v.toFixed(digits) : '—');
const text = (v) => (v === null || v === undefined || v === '' ? '—' : String(v));
const setText = (el, s) => { if (el.textContent !== s) el.textContent = s; };
const clockOf = (stampS) => (num(stampS) ? new Date(stampS * 1000).toISOString().slice(11, 23) : '—');
const FIX_QUALITY = { 0: 'invalid', 1: 'GPS', 2: 'DGPS', 3: 'PPS', 4: 'RTK fixed', 5: 'RTK float', 6: 'estimated', 7: 'manual', 8: 'simulation' };
const FIX_MODE = { 1: 'no fix', 2: '2D', 3: '3D' };
const LEVELS = [['OK', 'ok'], ['WARN', 'warn'], ['ERROR', 'bad'], ['STALE', 'bad']];

// ---------------------------------------------------------------- connection
let ws = null;
let retryMs = RETRY_MIN_MS;
let wantedRateHz = null;     // the user's choice, sent again after a reconnect
let allowCommands = false;
let recordingOn = false;
const arrivals = [];         // performance.now() of recent state messages

function setConn(label, cls) {
  const el = $('conn');
  setText(el, label);
  el.className = 'badge ' + cls;
}

function send(msg) {
  if (!ws || ws.readyState !== WebSocket.OPEN) return false;
  ws.send(JSON.stringify(msg));
  return true;
}

function connect() {
  setConn('connecting…', 'warn');
  const url = (location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws';
  const sock = new WebSocket(url);
  ws = sock;
  sock.onopen = () => {
    retryMs = RETRY_MIN_MS;
    stats.connects++;
    setConn('connected', 'ok');
    if (wantedRateHz) send({ type: 'rate', hz: wantedRateHz });
    updateControls();
  };
  sock.onmessage = (ev) => onMessage(ev.data);
  sock.onclose = () => {
    if (ws !== sock) return;
    ws = null;
    allowCommands = false;
    updateControls();
    const s = (retryMs / 1000).toFixed(1);
    setConn(`disconnected — retry in ${s} s`, 'bad');
    setTimeout(connect, retryMs);
    retryMs = Math.min(retryMs * 2, RETRY_MAX_MS);
  };
}

function onMessage(data) {
  let m;
  try {
    m = JSON.parse(data);
  } catch (e) {
    stats.badMessages++;
    return;
  }
  if (!m || typeof m !== 'object') { stats.badMessages++; return; }
  stats.messages++;
  switch (m.type) {
    case 'hello':
      stats.hello = m;
      allowCommands = !!m.allow_commands;
      if (m.version !== PROTOCOL_VERSION) {
        appendConsole('page', 'warn', `the node speaks protocol version ${m.version}, this page ${PROTOCOL_VERSION}: reload the page`);
      }
      if (!wantedRateHz && num(m.rate_hz)) selectRate(m.rate_hz);
      updateControls();
      break;
    case 'state': ingestState(m); break;
    case 'console': appendConsole(m.source, m.level, m.text, m.stamp); break;
    case 'command_result': showCommandResult(m); break;
    case 'command_answer': showCommandAnswer(m); break;
    case 'frame': appendFrame(m); break;
    case 'record_result': showRecordResult(m); break;
    case 'error': appendConsole('node', 'error', m.message || m.text || JSON.stringify(m)); break;
    default: break;  // newer node, older page: ignore what we do not know
  }
}

// ---------------------------------------------------------------- header controls
function selectRate(hz) {
  const sel = $('rate');
  const v = String(Math.round(hz));
  if (![...sel.options].some((o) => o.value === v)) sel.add(new Option(v, v));
  sel.value = v;
}

$('rate').addEventListener('change', (ev) => {
  wantedRateHz = Math.min(50, Math.max(1, parseInt(ev.target.value, 10)));
  send({ type: 'rate', hz: wantedRateHz });
});

$('record').addEventListener('click', () => send({ type: 'record', on: !recordingOn }));

function updateControls() {
  const connected = !!ws && ws.readyState === WebSocket.OPEN;
  const canCommand = connected && allowCommands;
  for (const b of document.querySelectorAll('#command-panel button')) b.disabled = !canCommand;
  $('command-input').disabled = !canCommand;
  $('record').disabled = !connected;
  $('rate').disabled = !connected;
  setText($('command-note'), !connected ? 'not connected'
    : allowCommands ? '' : 'commands are refused by the node (~allow_commands is false)');
}

setInterval(() => {
  // state messages per second over the last 3 s
  const now = performance.now();
  while (arrivals.length && arrivals[0] < now - 3000) arrivals.shift();
  const n = arrivals.length;
  stats.measuredRateHz = n >= 2 ? ((n - 1) * 1000) / Math.max(1, arrivals[n - 1] - arrivals[0]) : 0;
  setText($('rate-measured'), n >= 2 ? `${stats.measuredRateHz.toFixed(1)} msg/s` : '— msg/s');
}, 500);

// ---------------------------------------------------------------- state -> series
const rpyData = [[], [], [], [], [], [], []];   // t, roll, pitch, yaw, raw roll, raw pitch, raw yaw
const altData = [[], [], [], [], []];           // t, baro, gps, fused, the board's
const gpsTrack = [];                            // [e, n]
const fusedTrack = [];
let lastState = null;
let stateDirty = false;
let plotsDirty = false;
let trackDirty = false;

// Series whose values are angles in (-180, 180]: a wrap gets a gap, not a vertical line.
const RPY_WRAPPING = [false, false, true, false, false, true];

function pushSeries(data, t, values, wrapping) {
  const ts = data[0];
  if (ts.length && t < ts[ts.length - 1]) for (const a of data) a.length = 0;  // time went back (bag loop, restart)
  if (wrapping && ts.length) {
    const n = ts.length - 1;
    const jumps = wrapping.map((w, i) => w && num(values[i]) && num(data[i + 1][n]) && Math.abs(values[i] - data[i + 1][n]) > 180);
    if (jumps.some(Boolean)) {
      ts.push((ts[n] + t) / 2);
      for (let i = 0; i < values.length; i++) data[i + 1].push(jumps[i] || !num(values[i]) ? null : values[i]);
    }
  }
  ts.push(t);
  for (let i = 0; i < values.length; i++) data[i + 1].push(num(values[i]) ? values[i] : null);
  // drop what left the window, in batches so that splice is rare
  if (t - ts[0] > PLOT_WINDOW_S + 5) {
    let k = 0;
    while (k < ts.length && ts[k] < t - PLOT_WINDOW_S) k++;
    for (const a of data) a.splice(0, k);
  }
}

function pushTrack(track, p) {
  if (!Array.isArray(p) || !num(p[0]) || !num(p[1])) return;
  const last = track[track.length - 1];
  if (last && Math.abs(last[0] - p[0]) < 0.01 && Math.abs(last[1] - p[1]) < 0.01) return;
  track.push([p[0], p[1]]);
  if (track.length > MAX_TRACK_POINTS) track.splice(0, track.length - MAX_TRACK_POINTS / 2);
  trackDirty = true;
}

function ingestState(m) {
  stats.states++;
  stats.lastState = m;
  lastState = m;
  arrivals.push(performance.now());
  const t = num(m.stamp) ? m.stamp : Date.now() / 1000;
  const f = (m.orientation && m.orientation.rpy_deg) || [];
  const r = (m.raw_angles && m.raw_angles.rpy_deg) || [];
  pushSeries(rpyData, t, [f[0], f[1], f[2], r[0], r[1], r[2]], RPY_WRAPPING);
  const a = m.altitude || {};
  const b = m.board || {};
  pushSeries(altData, t, [a.baro_m, a.gps_m, a.fused_m, b.baro_alt_m]);
  if (m.track) {
    pushTrack(gpsTrack, m.track.gps_enu_m);
    pushTrack(fusedTrack, m.track.fused_enu_m);
  }
  stateDirty = plotsDirty = true;
}

// ---------------------------------------------------------------- attitude
function drawHorizon(canvas, rpy) {
  const ctx = canvas.getContext('2d');
  const W = canvas.width;
  const H = canvas.height;
  const tapeH = 34;
  const cx = W / 2;
  const cy = (H - tapeH) / 2;
  const R = Math.min(W, H - tapeH) / 2 - 4;
  ctx.clearRect(0, 0, W, H);
  const valid = Array.isArray(rpy) && num(rpy[0]) && num(rpy[1]);
  ctx.save();
  ctx.beginPath();
  ctx.arc(cx, cy, R, 0, 2 * Math.PI);
  ctx.clip();
  if (!valid) {
    ctx.fillStyle = '#30363d';
    ctx.fillRect(0, 0, W, H);
    ctx.restore();
    ctx.fillStyle = '#8893a0';
    ctx.font = '14px system-ui';
    ctx.textAlign = 'center';
    ctx.fillText('no data', cx, cy);
    return;
  }
  const rollRad = (rpy[0] * Math.PI) / 180;
  const noseUpDeg = -rpy[1];           // REP 103: + pitch is nose down
  const pxPerDeg = R / 40;
  ctx.translate(cx, cy);
  ctx.rotate(-rollRad);                // bank right: the horizon turns counter-clockwise
  ctx.translate(0, noseUpDeg * pxPerDeg);
  ctx.fillStyle = '#2f6fb0';
  ctx.fillRect(-3 * R, -200 * pxPerDeg, 6 * R, 200 * pxPerDeg);
  ctx.fillStyle = '#7a5230';
  ctx.fillRect(-3 * R, 0, 6 * R, 200 * pxPerDeg);
  ctx.strokeStyle = '#fff';
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(-3 * R, 0);
  ctx.lineTo(3 * R, 0);
  ctx.stroke();
  ctx.lineWidth = 1;
  ctx.fillStyle = '#fff';
  ctx.font = '10px system-ui';
  ctx.textBaseline = 'middle';
  for (let p = -90; p <= 90; p += 5) {
    if (p === 0 || Math.abs(p - noseUpDeg) > 45) continue;
    const y = -p * pxPerDeg;
    const half = p % 10 === 0 ? R * 0.28 : R * 0.12;
    ctx.beginPath();
    ctx.moveTo(-half, y);
    ctx.lineTo(half, y);
    ctx.stroke();
    if (p % 10 === 0) {
      ctx.textAlign = 'right';
      ctx.fillText(String(Math.abs(p)), -half - 4, y);
      ctx.textAlign = 'left';
      ctx.fillText(String(Math.abs(p)), half + 4, y);
    }
  }
  ctx.restore();

  // the fixed aircraft symbol
  ctx.strokeStyle = '#ffd33d';
  ctx.lineWidth = 3;
  ctx.beginPath();
  ctx.moveTo(cx - R * 0.55, cy);
  ctx.lineTo(cx - R * 0.18, cy);
  ctx.lineTo(cx - R * 0.08, cy + R * 0.08);
  ctx.moveTo(cx + R * 0.55, cy);
  ctx.lineTo(cx + R * 0.18, cy);
  ctx.lineTo(cx + R * 0.08, cy + R * 0.08);
  ctx.stroke();
  ctx.fillStyle = '#ffd33d';
  ctx.fillRect(cx - 2, cy - 2, 4, 4);

  // roll scale at the top, pointer turning with the bank
  ctx.strokeStyle = '#fff';
  ctx.lineWidth = 1.5;
  for (const d of [-60, -45, -30, -20, -10, 0, 10, 20, 30, 45, 60]) {
    const a = ((d - 90) * Math.PI) / 180;
    const len = d % 30 === 0 ? 10 : 6;
    ctx.beginPath();
    ctx.moveTo(cx + Math.cos(a) * R, cy + Math.sin(a) * R);
    ctx.lineTo(cx + Math.cos(a) * (R - len), cy + Math.sin(a) * (R - len));
    ctx.stroke();
  }
  ctx.save();
  ctx.translate(cx, cy);
  ctx.rotate(-rollRad);
  ctx.fillStyle = '#ffd33d';
  ctx.beginPath();
  ctx.moveTo(0, -R + 12);
  ctx.lineTo(-6, -R + 22);
  ctx.lineTo(6, -R + 22);
  ctx.closePath();
  ctx.fill();
  ctx.restore();
  ctx.beginPath();
  ctx.arc(cx, cy, R, 0, 2 * Math.PI);
  ctx.strokeStyle = '#30363d';
  ctx.stroke();

  // heading tape (compass heading = 90° − ENU yaw)
  const ty = H - tapeH;
  ctx.fillStyle = '#0d1117';
  ctx.fillRect(0, ty, W, tapeH);
  if (num(rpy[2])) {
    const hdg = (((90 - rpy[2]) % 360) + 360) % 360;
    const pxPerHdg = W / 90;
    ctx.strokeStyle = '#dde3ea';
    ctx.fillStyle = '#dde3ea';
    ctx.font = '10px system-ui';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    const names = { 0: 'N', 90: 'E', 180: 'S', 270: 'W' };
    for (let h = Math.ceil((hdg - 50) / 5) * 5; h <= hdg + 50; h += 5) {
      const x = cx + (h - hdg) * pxPerHdg;
      const hh = ((h % 360) + 360) % 360;
      ctx.beginPath();
      ctx.moveTo(x, ty);
      ctx.lineTo(x, ty + (hh % 10 === 0 ? 8 : 4));
      ctx.stroke();
      if (hh % 30 === 0) ctx.fillText(names[hh] || String(hh), x, ty + 10);
    }
    ctx.fillStyle = '#ffd33d';
    ctx.beginPath();
    ctx.moveTo(cx, ty + 1);
    ctx.lineTo(cx - 5, ty - 6);
    ctx.lineTo(cx + 5, ty - 6);
    ctx.closePath();
    ctx.fill();
    ctx.textBaseline = 'bottom';
    ctx.fillText(`hdg ${hdg.toFixed(0)}°`, cx, H - 1);
  }
}

// ---------------------------------------------------------------- plots
const plotAxes = () => [
  { stroke: '#8893a0', grid: { stroke: '#30363d', width: 1 }, ticks: { stroke: '#30363d' } },
  { stroke: '#8893a0', grid: { stroke: '#30363d', width: 1 }, ticks: { stroke: '#30363d' }, size: 50 },
];
const plotWidth = (el) => Math.max(300, el.clientWidth || 600);

function makePlot(el, series, data) {
  return new uPlot({
    width: plotWidth(el),
    height: 230,
    scales: { x: { time: true } },
    series: [{ label: 'time' }, ...series],
    axes: plotAxes(),
    cursor: { drag: { x: false, y: false } },
  }, data, el);
}

const rpyPlot = makePlot($('rpy-plot'), [
  { label: 'roll', stroke: '#f85149', width: 1.5, value: (u, v) => fmt(v, 1) },
  { label: 'pitch', stroke: '#3fb950', width: 1.5, value: (u, v) => fmt(v, 1) },
  { label: 'yaw', stroke: '#58a6ff', width: 1.5, value: (u, v) => fmt(v, 1) },
  { label: 'roll raw', stroke: '#f85149', width: 1, dash: [4, 4], value: (u, v) => fmt(v, 1) },
  { label: 'pitch raw', stroke: '#3fb950', width: 1, dash: [4, 4], value: (u, v) => fmt(v, 1) },
  { label: 'yaw raw', stroke: '#58a6ff', width: 1, dash: [4, 4], value: (u, v) => fmt(v, 1) },
], rpyData);
const altPlot = makePlot($('alt-plot'), [
  { label: 'barometer', stroke: '#d29922', width: 1.5, value: (u, v) => fmt(v, 1) },
  { label: 'GPS', stroke: '#f0883e', width: 1, dash: [3, 3], value: (u, v) => fmt(v, 1) },
  { label: 'blend', stroke: '#58a6ff', width: 2, value: (u, v) => fmt(v, 1) },
  { label: 'board', stroke: '#bc8cff', width: 1.5, dash: [6, 3], value: (u, v) => fmt(v, 1) },
], altData);

new ResizeObserver(() => {
  rpyPlot.setSize({ width: plotWidth($('rpy-plot')), height: 230 });
  altPlot.setSize({ width: plotWidth($('alt-plot')), height: 230 });
}).observe(document.querySelector('main'));

// ---------------------------------------------------------------- track
function niceStep(span) {
  const raw = span / 6;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const k of [1, 2, 5, 10]) if (k * p >= raw) return k * p;
  return 10 * p;
}

function drawTrack() {
  const c = $('track');
  const ctx = c.getContext('2d');
  const W = c.width;
  const H = c.height;
  const margin = 28;
  ctx.clearRect(0, 0, W, H);
  let minE = Infinity; let maxE = -Infinity; let minN = Infinity; let maxN = -Infinity;
  for (const tr of [gpsTrack, fusedTrack]) {
    for (const [e, n] of tr) {
      if (e < minE) minE = e;
      if (e > maxE) maxE = e;
      if (n < minN) minN = n;
      if (n > maxN) maxN = n;
    }
  }
  if (!Number.isFinite(minE)) { minE = -10; maxE = 10; minN = -10; maxN = 10; }
  // at least 20 m across, equal scale on both axes
  const span = Math.max(20, maxE - minE, maxN - minN) * 1.1;
  const midE = (minE + maxE) / 2;
  const midN = (minN + maxN) / 2;
  const scale = Math.min(W - 2 * margin, H - 2 * margin) / span;
  const X = (e) => W / 2 + (e - midE) * scale;
  const Y = (n) => H / 2 - (n - midN) * scale;
  const step = niceStep(span);
  ctx.strokeStyle = '#30363d';
  ctx.fillStyle = '#8893a0';
  ctx.font = '10px system-ui';
  ctx.lineWidth = 1;
  const e0 = Math.ceil((midE - W / 2 / scale) / step) * step;
  const n0 = Math.ceil((midN - H / 2 / scale) / step) * step;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'bottom';
  for (let e = e0; X(e) <= W; e += step) {
    ctx.beginPath(); ctx.moveTo(X(e), 0); ctx.lineTo(X(e), H); ctx.stroke();
    ctx.fillText(`${+e.toFixed(3)}`, X(e), H - 2);
  }
  ctx.textAlign = 'left';
  ctx.textBaseline = 'middle';
  for (let n = n0; Y(n) >= 0; n += step) {
    ctx.beginPath(); ctx.moveTo(0, Y(n)); ctx.lineTo(W, Y(n)); ctx.stroke();
    ctx.fillText(`${+n.toFixed(3)}`, 2, Y(n) - 6);
  }
  ctx.fillStyle = '#dde3ea';
  ctx.textAlign = 'right';
  ctx.textBaseline = 'top';
  ctx.fillText(`E → (m), N ↑ (m), grid ${step} m`, W - 4, 4);
  // origin: the first good fix
  ctx.strokeStyle = '#8893a0';
  ctx.beginPath(); ctx.arc(X(0), Y(0), 4, 0, 2 * Math.PI); ctx.stroke();

  if (gpsTrack.length) {
    ctx.fillStyle = '#f0883e';
    for (const [e, n] of gpsTrack) ctx.fillRect(X(e) - 1, Y(n) - 1, 2, 2);
  }
  if (fusedTrack.length > 1) {
    ctx.strokeStyle = '#58a6ff';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(X(fusedTrack[0][0]), Y(fusedTrack[0][1]));
    for (const [e, n] of fusedTrack) ctx.lineTo(X(e), Y(n));
    ctx.stroke();
  }
  const mark = (tr, color) => {
    if (!tr.length) return;
    const [e, n] = tr[tr.length - 1];
    ctx.fillStyle = color;
    ctx.beginPath(); ctx.arc(X(e), Y(n), 5, 0, 2 * Math.PI); ctx.fill();
  };
  mark(gpsTrack, '#f0883e');
  mark(fusedTrack, '#58a6ff');
}

$('track-clear').addEventListener('click', () => {
  gpsTrack.length = 0;
  fusedTrack.length = 0;
  trackDirty = true;
});

// ---------------------------------------------------------------- numbers
let counterKeys = '';
function renderDriver(d) {
  const lvl = d && LEVELS[d.level];
  const badge = $('driver-level');
  setText(badge, lvl ? lvl[0] : '—');
  badge.className = 'badge ' + (lvl ? lvl[1] : '');
  setText($('driver-message'), text(d && d.message));
  const counters = (d && d.counters) || {};
  const keys = Object.keys(counters);
  const table = $('driver-counters');
  if (keys.join('\n') !== counterKeys) {
    counterKeys = keys.join('\n');
    table.replaceChildren(...keys.map((k) => {
      const tr = document.createElement('tr');
      const th = document.createElement('th');
      th.textContent = k;
      tr.append(th, document.createElement('td'));
      return tr;
    }));
  }
  keys.forEach((k, i) => setText(table.rows[i].cells[1], text(counters[k])));
}

function renderState(m) {
  setText($('stamp'), clockOf(m.stamp));
  const f = (m.orientation && m.orientation.rpy_deg) || [];
  const r = (m.raw_angles && m.raw_angles.rpy_deg) || [];
  drawHorizon($('horizon-filtered'), f);
  drawHorizon($('horizon-raw'), r);
  const b = m.board || {};
  const br = b.rpy_deg || [];
  const bw = b.raw_rpy_deg || [];
  drawHorizon($('horizon-board'), b.rpy_deg || null);
  setText($('board-roll'), fmt(br[0], 1));
  setText($('board-pitch'), fmt(br[1], 1));
  setText($('board-yaw'), fmt(br[2], 1));
  setText($('board-raw-roll'), fmt(bw[0], 1));
  setText($('board-raw-pitch'), fmt(bw[1], 1));
  setText($('board-raw-yaw'), fmt(bw[2], 1));
  setText($('board-lat'), fmt(b.lat_deg, 7));
  setText($('board-lon'), fmt(b.lon_deg, 7));
  setText($('board-fix-alt'), fmt(b.alt_m, 1));
  const v = b.velocity_enu_mps || [];
  setText($('board-vel'), v.length ? `${fmt(v[0], 1)} ${fmt(v[1], 1)} ${fmt(v[2], 1)}` : '—');
  setText($('alt-fused'), fmt((m.altitude || {}).fused_m, 1));
  setText($('alt-board'), fmt(b.baro_alt_m, 1));
  setText($('att-roll'), fmt(f[0], 1));
  setText($('att-pitch'), fmt(f[1], 1));
  setText($('att-yaw'), fmt(f[2], 1));
  setText($('raw-roll'), fmt(r[0], 1));
  setText($('raw-pitch'), fmt(r[1], 1));
  setText($('raw-yaw'), fmt(r[2], 1));
  $('attitude-table').dataset.stamp = num(m.stamp) ? String(m.stamp) : '';

  const g = m.gps || {};
  setText($('gps-time'), text(g.time_utc));
  setText($('gps-lat'), fmt(g.lat_deg, 7));
  setText($('gps-lon'), fmt(g.lon_deg, 7));
  setText($('gps-alt'), fmt(g.alt_msl_m, 1));
  setText($('gps-sats'), text(g.sats));
  setText($('gps-dop'), `${fmt(g.hdop, 2)} / ${fmt(g.vdop, 2)}`);
  setText($('gps-quality'), num(g.fix_quality) ? `${g.fix_quality} (${FIX_QUALITY[g.fix_quality] || '?'})` : '—');
  setText($('gps-mode'), num(g.fix_mode) ? `${g.fix_mode} (${FIX_MODE[g.fix_mode] || '?'})` : '—');
  setText($('gps-speed'), num(g.speed_mps) ? `${g.speed_mps.toFixed(2)} m/s (${(g.speed_mps * 3.6).toFixed(1)} km/h)` : '—');
  setText($('gps-course'), fmt(g.course_deg, 1));
  setText($('gps-status'), text(g.status));
  $('gps-table').dataset.stamp = num(m.stamp) ? String(m.stamp) : '';

  renderDriver(m.driver);

  const rec = m.recording || {};
  recordingOn = !!rec.on;
  const btn = $('record');
  btn.classList.toggle('on', recordingOn);
  setText(btn, recordingOn ? '■ Stop recording' : '● Record');
  setText($('record-file'), recordingOn ? text(rec.file) : '');
}

// ---------------------------------------------------------------- console, commands
function appendConsole(source, level, msg, stampS) {
  const box = $('console');
  const atBottom = box.scrollTop + box.clientHeight >= box.scrollHeight - 4;
  const line = document.createElement('div');
  const lvl = ['debug', 'info', 'warn', 'error', 'fatal'].includes(level) ? level : 'info';
  line.className = lvl;
  const src = document.createElement('span');
  src.className = 'src';
  src.textContent = `${clockOf(num(stampS) ? stampS : Date.now() / 1000)} ${text(source)} `;
  line.append(src, `${lvl.toUpperCase()} ${text(msg)}`);
  box.append(line);
  while (box.childElementCount > MAX_CONSOLE_LINES) box.firstElementChild.remove();
  if (atBottom) box.scrollTop = box.scrollHeight;
  stats.consoleLines++;
}

$('console-clear').addEventListener('click', () => $('console').replaceChildren());

function sendCommand(frame) {
  const f = String(frame).trim();
  if (!f) return;
  if (f.length > MAX_COMMAND_LENGTH) {
    showCommandResult({ frame: f.slice(0, 20) + '…', ok: false, message: `longer than ${MAX_COMMAND_LENGTH} characters: not sent` });
    return;
  }
  if (!send({ type: 'command', frame: f })) showCommandResult({ frame: f, ok: false, message: 'not connected' });
}

for (const b of document.querySelectorAll('#command-panel .quick button')) {
  b.addEventListener('click', () => sendCommand(b.dataset.frame));
}
$('command-form').addEventListener('submit', (ev) => {
  ev.preventDefault();
  sendCommand($('command-input').value);
});

function showCommandResult(m) {
  stats.commandResults.push(m);
  if (stats.commandResults.length > 100) stats.commandResults.shift();
  const li = document.createElement('li');
  li.className = m.ok ? 'ok' : 'bad';
  li.textContent = `${clockOf(Date.now() / 1000)} ${text(m.frame)} ${m.ok ? 'ok' : 'refused'}: ${text(m.message)}`;
  const list = $('command-results');
  list.prepend(li);
  while (list.childElementCount > 50) list.lastElementChild.remove();
}

// ---------------------------------------------------------------- the board's frames
// "$PCD<name:value,...>*" -> {name: number}; the board's D payload (board-protocol.md).
function dataFields(textOfFrame) {
  const t = String(textOfFrame || '');
  const body = t.startsWith('$') && t.endsWith('*') ? t.slice(4, -1) : t;
  const out = {};
  for (const pair of body.split(',')) {
    const i = pair.indexOf(':');
    if (i <= 0) continue;
    const v = Number(pair.slice(i + 1));
    if (Number.isFinite(v)) out[pair.slice(0, i)] = v;
  }
  return out;
}

const MRAD_TO_DEG = 0.18 / Math.PI;
function anglesDeg(f, names) {
  return names.every((n) => num(f[n])) ? names.map((n) => f[n] * MRAD_TO_DEG) : null;
}

// The board's answer to the page's last request, decoded: what the thesis's program showed.
function showCommandAnswer(m) {
  stats.commandAnswers.push(m);
  if (stats.commandAnswers.length > 100) stats.commandAnswers.shift();
  const f = dataFields(m.text);
  const rpy = anglesDeg(f, ['x_c', 'y_c', 'z_c']);
  const raw = anglesDeg(f, ['x', 'y', 'z']);
  const q = ['q1', 'q2', 'q3', 'q4'].every((n) => num(f[n])) ? ['q1', 'q2', 'q3', 'q4'].map((n) => f[n]) : null;
  setText($('answer-frame'), `${text(m.frame)} at ${clockOf(m.stamp)}: ${text(m.text)}`);
  setText($('answer-rpy'), rpy ? rpy.map((x) => x.toFixed(1)).join(' / ') : '—');
  setText($('answer-raw'), raw ? raw.map((x) => x.toFixed(1)).join(' / ') : '—');
  setText($('answer-q'), q ? q.map((x) => x.toFixed(4)).join(' ') : '—');
  setText($('answer-alt'), fmt(f.altP, 2));
  $('command-answer').dataset.frame = String(m.frame || '');
}

const FRAME_CODES = ['D', 'G', 'E', 'L'];
const shownCodes = new Set();
function readFrameFilter() {
  shownCodes.clear();
  for (const c of document.querySelectorAll('input[name="frame-code"]')) if (c.checked) shownCodes.add(c.value);
  // lines already there of a code no longer ticked are hidden, and shown again with it
  for (const code of FRAME_CODES) $('frames').classList.toggle(`hide-${code}`, !shownCodes.has(code));
}
for (const c of document.querySelectorAll('input[name="frame-code"]')) c.addEventListener('change', readFrameFilter);
readFrameFilter();

function appendFrame(m) {
  const code = FRAME_CODES.includes(m.code) ? m.code : '?';
  if (code in stats.frames) stats.frames[code]++;
  if (!shownCodes.has(code)) return;  // a code not ticked is not kept
  const box = $('frames');
  const atBottom = box.scrollTop + box.clientHeight >= box.scrollHeight - 4;
  const line = document.createElement('div');
  line.className = `code-${code}`;
  line.textContent = `${clockOf(m.stamp)} ${text(m.text)}`;
  box.append(line);
  while (box.childElementCount > MAX_FRAME_LINES) box.firstElementChild.remove();
  if (atBottom) box.scrollTop = box.scrollHeight;
  stats.framesShown++;
  setText($('frames-count'), `${stats.framesShown} shown`);
}

$('frames-clear').addEventListener('click', () => $('frames').replaceChildren());

function showRecordResult(m) {
  stats.recordResults.push(m);
  if (stats.recordResults.length > 100) stats.recordResults.shift();
  appendConsole('record', m.ok ? 'info' : 'error',
    `${m.on ? 'start' : 'stop'} ${m.ok ? 'ok' : 'failed'}: ${text(m.message)}${m.file ? ' (' + m.file + ')' : ''}`);
}

// ---------------------------------------------------------------- render loop
let lastPlotMs = 0;
let lastTrackMs = 0;
function frame(nowMs) {
  requestAnimationFrame(frame);
  if (stateDirty && lastState) {
    stateDirty = false;
    stats.renders++;
    renderState(lastState);
  }
  if (plotsDirty && nowMs - lastPlotMs >= PLOT_PERIOD_MS) {
    plotsDirty = false;
    lastPlotMs = nowMs;
    rpyPlot.setData(rpyData);
    altPlot.setData(altData);
  }
  if (trackDirty && nowMs - lastTrackMs >= TRACK_PERIOD_MS) {
    trackDirty = false;
    lastTrackMs = nowMs;
    drawTrack();
  }
}

drawHorizon($('horizon-filtered'), null);
drawHorizon($('horizon-raw'), null);
drawHorizon($('horizon-board'), null);
drawTrack();
updateControls();
connect();
requestAnimationFrame(frame);
