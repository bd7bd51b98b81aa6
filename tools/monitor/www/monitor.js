// ema-monitor's page: receives the telemetry stream (docs/telemetry.md, as JSON) over the WebSocket at
// /stream and draws it. It only listens: it sends nothing, so nothing here can command the coils.
'use strict';

const AXES = ['x', 'y', 'z'];
const COLORS = ['#88c0d0', '#ebcb8b', '#b48ead'];
const S = {
  session: null, axes: 0, coils: 0, windowS: 20, paused: false, samples: 0, last: null, status: null,
  t: [], e: [[], [], []], unorm: [], cap: [], margin: [], y: [[], [], []], yd: [[], [], []],
  restartedAt: null, wsUp: false, dirty: false,
};
const plots = {};
window.ema = { S, plots };  // for the browser test and for a curious engineer's console

const $ = (id) => document.getElementById(id);
const num = (v, scale, digits) => (v === null || v === undefined ? 'n/a' : (v * scale).toFixed(digits));
const norm = (a) => Math.sqrt(a.reduce((s, v) => s + v * v, 0));
const clock = () => new Date().toLocaleTimeString();

function clearBuffers() {
  for (const k of ['t', 'unorm', 'cap', 'margin']) S[k] = [];
  for (const k of ['e', 'y', 'yd']) S[k] = [[], [], []];
}

function makePlot(el, series, scaleY) {
  const opts = {
    width: Math.max(320, el.clientWidth || 520), height: 210,
    scales: { x: { time: false }, y: scaleY || {} },
    series: [{ label: 't [s]', value: (u, v) => (v == null ? '-' : v.toFixed(2)) }, ...series],
    axes: [{ stroke: '#9fb3c8', grid: { stroke: '#263042' } }, { stroke: '#9fb3c8', grid: { stroke: '#263042' }, size: 60 }],
    cursor: { drag: { x: true, y: false } },
    legend: { live: true },
  };
  return new uPlot(opts, [[], ...series.map(() => [])], el);
}

function setupPlots(axes) {
  $('err').textContent = '';
  $('grad').textContent = '';
  const errSeries = [];
  for (let k = 0; k < axes; k++) errSeries.push({ label: 'e' + AXES[k] + ' [um]', stroke: COLORS[k], width: 1.5 });
  plots.err = makePlot($('err'), errSeries);
  plots.grad = makePlot($('grad'), [
    { label: '|u| [mT/m]', stroke: '#88c0d0', width: 1.5 },
    { label: 'cap [mT/m]', stroke: '#bf616a', width: 1.5, dash: [6, 4] },
    { label: 'margin [mT/m]', stroke: '#a3be8c', width: 1 },
  ], { range: (u, min, max) => [0, Math.max(max, 1e-3)] });
}

function setupCoils(coils) {
  const box = $('coils');
  box.textContent = '';
  for (let j = 0; j < coils; j++) {
    const row = document.createElement('div');
    row.className = 'coil';
    row.innerHTML = `<span>coil ${j}</span><div class="bar" id="bar${j}"><div class="fill" id="fill${j}"></div><div class="mid"></div></div>` +
      `<span><b id="v-i${j}">-</b> A of <b id="v-ilim${j}">-</b> A</span><span><b id="v-temp${j}">-</b> &deg;C</span>`;
    box.appendChild(row);
  }
}

function addEvent(text, cls) {
  const li = document.createElement('li');
  li.textContent = text;
  if (cls) li.className = cls;
  const list = $('events');
  list.insertBefore(li, list.firstChild);
  while (list.children.length > 100) list.removeChild(list.lastChild);
}

function checkSession(m) {
  if (S.session === m.session) return;
  if (S.session !== null) {
    S.restartedAt = clock();
    addEvent(`${S.restartedAt}: the controller restarted (new session); plots start again`, 'note');
  }
  S.session = m.session;
  clearBuffers();
}

function onSample(m) {
  checkSession(m);
  if (m.axes !== S.axes) { S.axes = m.axes; setupPlots(m.axes); }
  if (m.coils !== S.coils) { S.coils = m.coils; setupCoils(m.coils); }
  const u = norm(m.u_tpm);
  S.t.push(m.t_s);
  for (let k = 0; k < m.axes; k++) {
    S.e[k].push(m.e_m[k] * 1e6);
    S.y[k].push(m.y_m[k]);
    S.yd[k].push(m.yd_m[k]);
  }
  S.unorm.push(u * 1e3);
  S.cap.push(m.cap_tpm * 1e3);
  S.margin.push((m.cap_tpm - u) * 1e3);
  // The rolling window: drop what fell out of it (a paused view keeps its data until it resumes).
  if (!S.paused) {
    let cut = 0;
    while (cut < S.t.length && S.t[cut] < m.t_s - S.windowS) cut++;
    if (cut > 0) {
      for (const k of ['t', 'unorm', 'cap', 'margin']) S[k].splice(0, cut);
      for (const k of ['e', 'y', 'yd']) for (const a of S[k]) a.splice(0, cut);
    }
  }
  S.last = m;
  S.samples++;
  S.dirty = true;
}

function onEvent(m) {
  checkSession(m);
  const t = m.t_s.toFixed(3) + ' s';
  if (m.event === 'state') addEvent(`${t}  ${m.from} -> ${m.to}`, m.to === 'fault' ? 'fault' : '');
  else if (m.event === 'fault') addEvent(`${t}  fault latched: ${m.new_fault_names}`, 'fault');
  else if (m.event === 'reset') addEvent(`${t}  faults reset`, 'reset');
}

function onStatus(m) {
  S.status = m;
  const banner = $('banner');
  if (!m.receiving) {
    banner.textContent = m.silence_s < 0 ? 'waiting for the controller: no telemetry yet'
      : `no telemetry for ${m.silence_s.toFixed(1)} s: waiting for the controller (the view resumes on its own)`;
    banner.className = 'banner';
  } else if (m.restarted && S.restartedAt) {
    banner.textContent = `the controller restarted at ${S.restartedAt}; the view reconnected on its own`;
    banner.className = 'banner';
  } else {
    banner.className = 'banner hidden';
  }
  setConn();
  $('v-lost').textContent = m.lost;
  $('v-rejected').textContent = m.rejected;
}

function setConn() {
  const c = $('conn');
  if (!S.wsUp) { c.textContent = 'monitor connection lost: reconnecting'; c.className = 'badge bad'; return; }
  if (S.status && S.status.receiving) { c.textContent = 'live'; c.className = 'badge ok'; }
  else { c.textContent = 'no telemetry'; c.className = 'badge warn'; }
}

function drawXY() {
  const cv = $('xy');
  const g = cv.getContext('2d');
  const W = cv.width, H = cv.height, m = S.last;
  g.fillStyle = '#0d1117';
  g.fillRect(0, 0, W, H);
  if (!m) return;
  const one = m.axes === 1;
  // Horizontal: x (or time for one axis); vertical: y (or x). Fitted to what moved, at least 1 mm.
  const hx = one ? S.t : S.y[0].concat(S.yd[0]);
  const vy = one ? S.y[0].concat(S.yd[0]) : S.y[1].concat(S.yd[1]);
  if (hx.length === 0) return;
  const span = (a, min) => {
    let lo = Math.min(...a), hi = Math.max(...a);
    const pad = Math.max((hi - lo) * 0.15, min / 2);
    return [lo - pad, hi + pad];
  };
  const [x0, x1] = one ? [S.t[0], S.t[S.t.length - 1] + 1e-3] : span(hx, 1e-3);
  const [y0, y1] = span(vy, 1e-3);
  const px = (x) => 40 + (x - x0) / (x1 - x0) * (W - 50);
  const py = (y) => H - 25 - (y - y0) / (y1 - y0) * (H - 35);
  g.strokeStyle = '#263042';
  g.strokeRect(40, 10, W - 50, H - 35);
  g.fillStyle = '#6b7d90';
  g.font = '11px sans-serif';
  g.fillText(one ? 't [s]' : 'x [mm]', W - 50, H - 6);
  g.fillText(one ? 'x [mm]' : 'y [mm]', 2, 20);
  g.fillText(one ? x0.toFixed(1) : (x0 * 1e3).toFixed(2), 40, H - 12);
  g.fillText(one ? x1.toFixed(1) : (x1 * 1e3).toFixed(2), W - 90, H - 12);
  g.fillText((y1 * 1e3).toFixed(2), 2, 34);
  g.fillText((y0 * 1e3).toFixed(2), 2, H - 28);
  // The workspace box's edges where they fall in view.
  g.strokeStyle = '#bf616a';
  g.setLineDash([5, 4]);
  const wmin = m.workspace_min_m, wmax = m.workspace_max_m;
  const vlo = one ? wmin[0] : wmin[1], vhi = one ? wmax[0] : wmax[1];
  for (const v of [vlo, vhi]) if (v > y0 && v < y1) { g.beginPath(); g.moveTo(40, py(v)); g.lineTo(W - 10, py(v)); g.stroke(); }
  if (!one) for (const v of [wmin[0], wmax[0]]) if (v > x0 && v < x1) { g.beginPath(); g.moveTo(px(v), 10); g.lineTo(px(v), H - 25); g.stroke(); }
  g.setLineDash([]);
  const path = (xs, ys, color) => {
    g.strokeStyle = color; g.lineWidth = 1.5; g.beginPath();
    for (let i = 0; i < xs.length; i++) (i ? g.lineTo : g.moveTo).call(g, px(xs[i]), py(ys[i]));
    g.stroke();
  };
  path(one ? S.t : S.yd[0], one ? S.yd[0] : S.yd[1], '#d08770');
  path(one ? S.t : S.y[0], one ? S.y[0] : S.y[1], '#88c0d0');
  const n = S.t.length - 1;
  const dot = (x, y, color) => { g.fillStyle = color; g.beginPath(); g.arc(px(x), py(y), 4, 0, 7); g.fill(); };
  dot(one ? S.t[n] : S.yd[0][n], one ? S.yd[0][n] : S.yd[1][n], '#d08770');
  dot(one ? S.t[n] : S.y[0][n], one ? S.y[0][n] : S.y[1][n], '#88c0d0');
  // Inset: the whole workspace box and where the robot is in it.
  const iw = 90, ih = 70, ix = W - iw - 16, iy = 16;
  g.strokeStyle = '#bf616a'; g.strokeRect(ix, iy, iw, ih);
  const fx = (one ? 0.5 : (m.y_m[0] - wmin[0]) / (wmax[0] - wmin[0]));
  const fy = one ? (m.y_m[0] - wmin[0]) / (wmax[0] - wmin[0]) : (m.y_m[1] - wmin[1]) / (wmax[1] - wmin[1]);
  g.fillStyle = '#88c0d0'; g.beginPath(); g.arc(ix + fx * iw, iy + (1 - fy) * ih, 3, 0, 7); g.fill();
  g.fillStyle = '#6b7d90'; g.fillText('workspace', ix, iy + ih + 12);
  g.fillStyle = '#88c0d0'; g.fillText('robot', 46, 24);
  g.fillStyle = '#d08770'; g.fillText('reference', 86, 24);
}

function showValues() {
  const m = S.last;
  if (!m) return;
  $('v-t').textContent = m.t_s.toFixed(3);
  const st = $('state');
  st.textContent = m.state_name;
  st.className = 'badge ' + (m.state_name === 'fault' ? 'bad' : m.state_name === 'tracking' ? 'ok' : 'warn');
  $('v-faults').textContent = m.fault_names;
  $('v-state').textContent = m.state_name;
  $('v-latched').textContent = m.fault_names;
  const blockers = ['drivers', 'position', 'estimator', 'deadman'].filter((_, i) => m.arm_blockers & (1 << i));
  $('v-blockers').textContent = blockers.length ? blockers.join(', ') : 'nothing';
  for (let k = 0; k < 3; k++) {
    const has = k < m.axes;
    $('v-y' + k).textContent = has ? num(m.y_m[k], 1e3, 3) : '';
    $('v-yd' + k).textContent = has ? num(m.yd_m[k], 1e3, 3) : '';
    $('v-e' + k).textContent = has ? num(m.e_m[k], 1e6, 1) : '';
  }
  const u = norm(m.u_tpm);
  $('v-unorm').textContent = num(u, 1e3, 3);
  $('v-cap').textContent = num(m.cap_tpm, 1e3, 3);
  $('v-margin').textContent = num(m.cap_tpm - u, 1e3, 3);
  $('v-use').textContent = num(u / m.cap_tpm, 100, 1);
  $('v-limited').textContent = m.cap_limited ? 'at the cap' : m.current_limited ? 'at a current limit' :
    m.authority_ok ? '' : 'holding the reference needs more than the cap';
  for (let j = 0; j < m.coils; j++) {
    const i = m.current_a[j], lim = m.current_limit_a[j];
    $('v-i' + j).textContent = num(i, 1, 3);
    $('v-ilim' + j).textContent = num(lim, 1, 3);
    $('v-temp' + j).textContent = m.temperature_c[j] === null ? 'n/a' : m.temperature_c[j].toFixed(0);
    const f = lim ? Math.max(-1, Math.min(1, i / lim)) : 0;
    const fill = $('fill' + j);
    fill.style.left = (f >= 0 ? 50 : 50 + f * 50) + '%';
    fill.style.width = Math.abs(f) * 50 + '%';
    fill.className = 'fill' + (f < 0 ? ' neg' : '');
    $('bar' + j).className = 'bar' + (Math.abs(f) >= 0.999 ? ' limit' : '');
  }
  $('v-rate').textContent = num(m.tracker_rate_hz, 1, 1);
  $('v-latency').textContent = num(m.tracker_latency_s, 1e3, 1);
  $('v-est-age').textContent = num(m.estimator_age_s, 1e3, 1);
  $('v-est-sigma').textContent = num(m.estimator_sigma_m, 1e6, 2);
  $('v-nis').textContent = num(m.estimator_nis, 1, 2);
  $('v-est-health').textContent = m.estimator_diverged ? 'diverged' : m.estimator_starved ? 'starved' : 'healthy';
  $('v-wake50').textContent = num(m.wake_p50_us, 1, 0);
  $('v-wake99').textContent = num(m.wake_p99_us, 1, 0);
  $('v-wakemax').textContent = num(m.wake_max_us, 1, 0);
  $('v-comp50').textContent = num(m.compute_p50_us, 1, 0);
  $('v-comp99').textContent = num(m.compute_p99_us, 1, 0);
  $('v-compmax').textContent = num(m.compute_max_us, 1, 0);
  $('v-cycles').textContent = m.loop_cycles;
  $('v-overruns').textContent = m.loop_overruns;
  $('v-ringdrop').textContent = m.ring_dropped;
  $('v-senddrop').textContent = m.send_failed;
}

function render() {
  if (!S.dirty) return;
  S.dirty = false;
  showValues();
  if (S.paused) return;
  // Copies: uPlot keeps the arrays it is given, and ours keep growing while a paused plot must not.
  if (plots.err) plots.err.setData([S.t.slice(), ...S.e.slice(0, S.axes).map((a) => a.slice())]);
  if (plots.grad) plots.grad.setData([S.t.slice(), S.unorm.slice(), S.cap.slice(), S.margin.slice()]);
  drawXY();
}
setInterval(render, 100);

$('pause').addEventListener('click', () => {
  S.paused = !S.paused;
  $('pause').textContent = S.paused ? 'resume' : 'pause';
  S.dirty = true;
});
$('window').addEventListener('change', (e) => { S.windowS = Number(e.target.value); });

function connect() {
  const ws = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/stream' + location.search);
  ws.onopen = () => { S.wsUp = true; setConn(); };
  ws.onmessage = (e) => {
    const m = JSON.parse(e.data);
    if (m.type === 'sample') onSample(m);
    else if (m.type === 'event') onEvent(m);
    else if (m.type === 'status') onStatus(m);
  };
  ws.onclose = () => { S.wsUp = false; setConn(); setTimeout(connect, 1000); };
}
connect();
