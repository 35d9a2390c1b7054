// hil view: the browser page of the live view (docs/view.md is the contract of the JSON API).
// Plain ES2017, no build step; three.js (global THREE) and dygraphs (global Dygraph) come
// from Debian packages served by hil under /lib/.
'use strict';
(function () {
  const FRAMES_HELD_MAX = 30000;   // the server holds at most this many, so do we
  const EVENTS_HELD_MAX = 2000;
  const FRAMES_PER_REQUEST = 2000;
  const TRAIL_FRAMES = 500;        // 10 s of trail at the usual 20 ms frame period
  const GRID_SIZE_M = 10, GRID_STEP_M = 0.5;
  const FETCH_TIMEOUT_MS = 5000;   // a hung server must not stall a polling loop forever
  const SERIES_COLOURS = ['#4aa8ff', '#f5a623', '#2fbf71', '#e5484d', '#b07cff', '#2ec4c9', '#ff7ab8', '#c9c94a'];
  const XYZ_COLOURS = ['#e5484d', '#2fbf71', '#4aa8ff'];
  const ROTOR_COLOUR = { ok: 0x9aa4b1, saturated: 0xf5a623, disabled: 0xe5484d, failed: 0xe5484d };

  const S = {
    status: null, run: null, report: null,
    frames: [], framesNext: 0, events: [], eventsNext: 0, eventsNotShown: 0,
    marks: [],                 // vertical lines in the plots: {t, colour}
    hasEsc: false, hasCan: false,
    framesStopped: false, finishing: false,
    cursorT: 0, tEnd: 0, playing: false, speed: 1, lastTick: null,
    plotsDirty: false, shownKey: null, errors: {},
  };
  const $ = (id) => document.getElementById(id);
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const num = (v) => (typeof v === 'number' && isFinite(v) ? v : null);
  const fmt = (v, d) => (num(v) === null ? '–' : v.toFixed(d).replace(/^-(0\.?0*)$/, '$1'));
  const vec = (a, d) => (Array.isArray(a) ? a.map((v) => fmt(v, d)).join('  ') : '–');
  const bitCount = (m) => { let n = 0; for (m = m >>> 0; m; m >>>= 1) n += m & 1; return n; };
  const bitSet = (m, i) => ((m >>> 0) & (1 << i)) !== 0;
  const isRecorded = () => !!S.status && S.status.mode === 'recorded';
  const nRotors = () => (S.run && S.run.rotors ? S.run.rotors.length : 0);

  // ---------------------------------------------------------------- networking

  async function getJSON(path, allow404) {
    const abort = new AbortController();
    const timer = setTimeout(() => abort.abort(), FETCH_TIMEOUT_MS);
    try {
      const r = await fetch(path, { cache: 'no-store', signal: abort.signal });
      if (allow404 && r.status === 404) return null;
      if (!r.ok) throw Object.assign(new Error(path.split('?')[0] + ': HTTP ' + r.status), { status: r.status });
      return await r.json();
    } finally {
      clearTimeout(timer);
    }
  }

  // Each loop reports its own health, so one failing endpoint is not hidden by another's success.
  function noteOk(name) { delete S.errors[name]; showConnection(); }
  function noteError(name, e) {
    // 503: the server is up but the run is not configured yet (hil waits for config.yaml).
    S.errors[name] = e && e.status === 503 ? { waiting: true, text: 'waiting for the run to start' }
      : { text: 'server not reachable, retrying: ' + (e && e.name === 'AbortError' ? 'timeout' : String((e && e.message) || e)) };
    showConnection();
  }
  function showConnection() {
    const el = $('conn'), errors = Object.values(S.errors), bad = errors.find((x) => !x.waiting);
    el.classList.toggle('error', !!bad);
    el.textContent = errors.length ? (bad || errors[0]).text
      : (S.framesStopped || isRecorded() ? 'connected (run loaded)' : 'connected, polling');
  }

  // Run fn every ms (after the previous call finished, so calls never overlap); fn returns
  // STOP to end the loop. Errors are shown and the loop retries.
  const STOP = {};
  function every(name, ms, fn) {
    const tick = async () => {
      let delay = ms;
      try {
        const r = await fn();
        noteOk(name);
        if (r === STOP) return;
      } catch (e) {
        noteError(name, e);
        delay = Math.max(ms, 1000);
      }
      setTimeout(tick, delay);
    };
    tick();
  }

  async function retry(name, fn) {
    for (;;) {
      try { const r = await fn(); noteOk(name); return r; } catch (e) { noteError(name, e); await sleep(1000); }
    }
  }

  // One frames pull at a time: the live loop and the catch-up after "ended" must not request
  // the same `since` twice and append duplicates.
  let framesPull = null;
  function pullFrames() {
    const done = () => { framesPull = null; };  // (Promise.finally is ES2018)
    if (!framesPull) framesPull = pullFramesNow().then(done, (e) => { done(); throw e; });
    return framesPull;
  }
  async function pullFramesNow() {
    for (;;) {
      const r = await getJSON('/api/frames?since=' + S.framesNext + '&max=' + FRAMES_PER_REQUEST);
      const got = r.frames || [];
      addFrames(got);
      if (typeof r.next === 'number') S.framesNext = Math.max(S.framesNext, r.next);
      if (got.length < FRAMES_PER_REQUEST) return;
    }
  }

  async function pullEvents(untilEmpty) {
    for (let i = 0; i < 50; i++) {
      const r = await getJSON('/api/events?since=' + S.eventsNext);
      const got = r.events || [];
      S.eventsNotShown = r.not_shown || 0;
      addEvents(got);
      if (typeof r.next === 'number') S.eventsNext = Math.max(S.eventsNext, r.next);
      if (!untilEmpty || got.length === 0) return;
    }
  }

  // A drill's report: the server says "ended" once it is written. `hil fly` has none.
  async function pullReport() {
    if (!S.run || !S.run.drill) { $('report-body').textContent = 'no report: not a drill'; return; }
    try {
      const r = await getJSON('/api/report', true);
      noteOk('report');
      if (r) { showReport(r); return; }
    } catch (e) { noteError('report', e); }
    $('report-body').textContent = 'no report for this run';
  }

  // ---------------------------------------------------------------- data

  function addFrames(list) {
    for (const f of list) {
      const last = S.frames[S.frames.length - 1];
      if (last && f.seq <= last.seq) continue;
      // A series that appears (ESC telemetry, CAN load) changes the rows: rebuild them first.
      if (!S.hasEsc && Array.isArray(f.rotor_esc_radps)) { S.hasEsc = true; resetPlot('plot-rotors'); }
      if (!S.hasCan && num(f.can_bus_load) !== null) { S.hasCan = true; resetPlot('plot-can'); }
      S.frames.push(f);
      for (const p of PLOTS) p.rows.push(p.row(f));
    }
    const excess = S.frames.length - FRAMES_HELD_MAX;
    if (excess > 0) {
      S.frames.splice(0, excess);
      for (const p of PLOTS) p.rows.splice(0, excess);
    }
    if (list.length) { S.plotsDirty = true; showFrame(); }  // hooks follow without waiting for a repaint
    const n = $('frames-count');
    n.dataset.n = String(S.frames.length);
    n.textContent = S.frames.length + ' frames';
  }

  function addEvents(list) {
    const box = $('events');
    const atBottom = box.scrollTop + box.clientHeight >= box.scrollHeight - 20;
    for (const e of list) {
      S.events.push(e);
      box.appendChild(eventElement(e));
      if (num(e.t) !== null && /warn|error|fatal|crit/.test(e.severity || '')) {
        S.marks.push({ t: e.t, colour: /warn/.test(e.severity) ? '#f5a623' : '#e5484d' });
        S.plotsDirty = true;
      }
    }
    while (S.events.length > EVENTS_HELD_MAX) { S.events.shift(); box.removeChild(box.firstChild); }
    // Live: follow the newest event unless the user scrolled up to read older ones.
    if (list.length && !isRecorded() && atBottom) box.scrollTop = box.scrollHeight;
    $('events-info').textContent = '(' + S.events.length +
      (S.eventsNotShown ? ', ' + S.eventsNotShown + ' not shown' : '') + ')';
  }

  function eventElement(e) {
    const el = document.createElement('div');
    el.className = 'event';
    el.dataset.t = num(e.t) === null ? '' : String(e.t);
    el.dataset.severity = e.severity || '';
    for (const [cls, text] of [['t', num(e.t) === null ? '–' : e.t.toFixed(3)], ['node', e.node || ''], ['text', e.text || '']]) {
      const span = document.createElement('span');
      span.className = cls;
      span.textContent = text;
      el.appendChild(span);
    }
    el.title = (e.severity || '') + ' ' + (e.node || '') + ': ' + (e.text || '');
    return el;
  }

  // Largest frame index whose time is <= t (0 when t is before the first frame).
  function frameIndexAt(t) {
    const f = S.frames;
    let lo = 0, hi = f.length - 1;
    if (hi < 0 || f[0].t > t) return 0;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (f[mid].t <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function shownIndex() { return isRecorded() ? frameIndexAt(S.cursorT) : S.frames.length - 1; }

  // ---------------------------------------------------------------- header and readouts

  function showStatus(st) {
    S.status = st;
    $('run-name').textContent = st.run || '–';
    $('view-mode').textContent = st.mode || '–';
    const state = $('state');
    state.textContent = st.state || '–';
    state.dataset.state = st.state || '';
    const c = [];
    if (st.frames_evicted) c.push(st.frames_evicted + ' frames evicted');
    if (st.events_not_shown) c.push(st.events_not_shown + ' events not shown');
    if (st.log_damaged_regions) c.push(st.log_damaged_regions + ' damaged log regions');
    $('counts').textContent = c.join(' · ');
    showVerdict();
    if (!isRecorded() && S.frames.length === 0) { showSimTime(num(st.sim_time_s)); showControllerMode(null); }
  }

  function showRun(run) {
    S.run = run;
    $('run-info').textContent = [run.airframe, run.wiring, run.drill].filter(Boolean).join(' · ');
    const faults = run.faults || [];
    $('faults').textContent = faults.length
      ? 'faults: ' + faults.map((f) => fmt(f.t_s, 3) + ' s ' + (f.text || '')).join(', ') : '';
    for (const f of faults) if (num(f.t_s) !== null) S.marks.push({ t: f.t_s, colour: '#e5484d' });
    $('can-msg').textContent = run.wiring === 'sil' ? 'no CAN bus in SIL' : 'no CAN bus load in this run';
    buildRotorTable();
  }

  function showSimTime(t) {
    const el = $('sim-time');
    el.textContent = t === null ? '–' : t.toFixed(2) + ' s';
    el.dataset.t = t === null ? '' : String(Math.round(t * 1000) / 1000);
  }

  function showVerdict() {
    const v = (S.status && S.status.verdict) || (S.report && S.report.verdict) || '';
    const el = $('verdict');
    el.dataset.verdict = String(v);
    el.textContent = v ? 'verdict: ' + v : '';
    el.classList.toggle('hidden', !v);
  }

  function showControllerMode(f) {
    const mode = f ? f.mode || '' : (S.status && S.status.controller_mode) || '';
    const el = $('mode-badge');
    el.dataset.mode = mode;
    if (mode === 'failsafe') {
      const off = [];
      for (let i = 0; i < nRotors(); i++) if (f && bitSet(f.disabled_mask | f.failed_mask, i)) off.push(i + 1);
      el.textContent = 'failed: rotors off' + (off.length ? ' (' + off.join(', ') + ')' : '');
    } else {
      el.textContent = mode || 'no command yet';
    }
  }

  const readoutCells = {};
  const READOUTS = [
    ['t', 's', (f) => fmt(f.t, 3)],
    ['p_W', 'm', (f) => vec(f.p_W_m, 3)],
    ['|e_p|', 'm', (f) => fmt(f.e_p_m, 4)],
    ['e_p_W', 'm', (f) => vec(f.e_p_W_m, 3)],
    ['roll pitch yaw', 'deg', (f) => vec(f.rpy_deg, 1)],
    ['ω_B', 'rad/s', (f) => vec(f.omega_B_radps, 2)],
    ['controller', '', (f) => f.mode || '–'],
    ['CAN load', '%', (f) => (num(f.can_bus_load) === null ? 'n/a' : (100 * f.can_bus_load).toFixed(1))],
  ];
  function buildReadouts() {
    const table = $('readout-table');
    for (const [name, unit] of READOUTS) {
      const tr = table.insertRow();
      tr.insertCell().textContent = name + (unit ? ' [' + unit + ']' : '');
      readoutCells[name] = tr.insertCell();
    }
  }
  function buildRotorTable() {
    const table = $('rotor-table');
    table.textContent = '';
    const head = table.createTHead().insertRow();
    for (const h of ['rotor', 'cmd rad/s', 'ESC rad/s', 'state']) {
      const th = document.createElement('th'); th.textContent = h; head.appendChild(th);
    }
    const body = table.createTBody();
    for (let i = 0; i < nRotors(); i++) {
      const tr = body.insertRow();
      for (let k = 0; k < 4; k++) tr.insertCell();
      tr.cells[0].textContent = String(i + 1);
    }
  }
  function showReadouts(f) {
    for (const [name, , get] of READOUTS) readoutCells[name].textContent = f ? get(f) : '–';
    // The shown frame's position as numbers, for scripts and the browser tests.
    $('readout-table').dataset.p = f ? f.p_W_m.join(',') : '';
    const rows = $('rotor-table').tBodies[0];
    if (!rows) return;
    for (let i = 0; i < rows.rows.length; i++) {
      const c = rows.rows[i].cells;
      c[1].textContent = f ? fmt((f.rotor_cmd_radps || [])[i], 0) : '–';
      c[2].textContent = f && f.rotor_esc_radps ? fmt(f.rotor_esc_radps[i], 0) : '–';
      const st = f ? rotorState(f, i) : 'ok';
      c[3].textContent = { ok: 'ok', saturated: 'SAT', failed: 'FAILED', disabled: 'OFF' }[st];
      c[3].className = st === 'ok' ? 'flag-ok' : st === 'saturated' ? 'flag-sat' : 'flag-off';
    }
  }
  function rotorState(f, i) {
    if (bitSet(f.failed_mask, i)) return 'failed';
    if (bitSet(f.disabled_mask, i)) return 'disabled';
    return bitSet(f.saturated_mask, i) ? 'saturated' : 'ok';
  }

  // Header hooks, readouts and recorded-mode event dimming follow the shown frame.
  function showFrame() {
    const i = shownIndex(), f = S.frames[i] || null;
    if (isRecorded()) showSimTime(S.cursorT);
    else if (f) showSimTime(f.t);
    const key = f ? f.seq : null;
    if (key === S.shownKey) return;
    S.shownKey = key;
    showControllerMode(f);
    showReadouts(f);
    if (isRecorded()) {
      for (const el of $('events').children) {
        el.classList.toggle('future', el.dataset.t !== '' && Number(el.dataset.t) > S.cursorT + 1e-9);
      }
    }
  }

  function showReport(r) {
    S.report = r;
    const table = document.createElement('table');
    table.className = 'kv';
    for (const [k, v] of Object.entries(r)) {
      let text;
      if (v === null) text = '–';
      else if (typeof v === 'number') text = Number.isInteger(v) ? String(v) : String(Number(v.toFixed(4)));
      else if (typeof v === 'string' || typeof v === 'boolean') text = String(v);
      else if (Array.isArray(v) && v.length <= 8 && v.every((x) => typeof x === 'number')) {
        text = v.map((x) => Number(x.toFixed(3))).join(', ');
      } else continue;   // nested objects: see report.json itself
      const tr = table.insertRow();
      tr.insertCell().textContent = k;
      tr.insertCell().textContent = text;
    }
    const body = $('report-body');
    body.textContent = '';
    body.classList.remove('muted');
    body.appendChild(table);
    $('report').dataset.loaded = 'true';
    // The report panel takes room from the event list: keep the newest event in view.
    if (!isRecorded()) $('events').scrollTop = $('events').scrollHeight;
    showVerdict();
  }

  // ---------------------------------------------------------------- plots (dygraphs)

  const rotorLabels = () => {
    const l = [];
    for (let i = 1; i <= nRotors(); i++) l.push('cmd ' + i);
    if (S.hasEsc) for (let i = 1; i <= nRotors(); i++) l.push('esc ' + i);
    return l;
  };
  const PLOTS = [
    { id: 'plot-ep', labels: () => ['|e_p|'], colours: () => ['#4aa8ff'], opts: { includeZero: true },
      row: (f) => [f.t, num(f.e_p_m)] },
    { id: 'plot-rpy', labels: () => ['roll', 'pitch', 'yaw'], colours: () => XYZ_COLOURS,
      row: (f) => [f.t].concat([0, 1, 2].map((k) => num((f.rpy_deg || [])[k]))) },
    { id: 'plot-omega', labels: () => ['ωx', 'ωy', 'ωz'], colours: () => XYZ_COLOURS,
      row: (f) => [f.t].concat([0, 1, 2].map((k) => num((f.omega_B_radps || [])[k]))) },
    { id: 'plot-rotors', labels: rotorLabels, legendName: (l) => (/^cmd /.test(l) ? l.slice(4) : null),
      colours: () => rotorLabels().map((l) => SERIES_COLOURS[(parseInt(l.split(' ')[1], 10) - 1) % SERIES_COLOURS.length]),
      series: () => {
        const s = {};
        for (let i = 1; i <= nRotors(); i++) s['esc ' + i] = { strokePattern: [5, 3] };
        return s;
      },
      row: (f) => {
        const r = [f.t];
        for (let i = 0; i < nRotors(); i++) r.push(num((f.rotor_cmd_radps || [])[i]));
        if (S.hasEsc) for (let i = 0; i < nRotors(); i++) r.push(num((f.rotor_esc_radps || [])[i]));
        return r;
      } },
    { id: 'plot-sat', labels: () => ['saturated'], colours: () => ['#f5a623'],
      opts: { stepPlot: true, fillGraph: true, includeZero: true },
      row: (f) => [f.t, bitCount(f.saturated_mask || 0)] },
    { id: 'plot-can', labels: () => ['load %'], colours: () => ['#b07cff'], needs: () => S.hasCan,
      opts: { includeZero: true }, row: (f) => [f.t, num(f.can_bus_load) === null ? null : 100 * f.can_bus_load] },
  ];
  for (const p of PLOTS) p.rows = [];

  function resetPlot(id) {
    const p = PLOTS.find((q) => q.id === id);
    if (p.chart) { p.chart.destroy(); p.chart = null; p.cursor = null; }
    p.rows = S.frames.map(p.row);  // the row layout changed: rebuild from the frames held
  }

  // Fault times and warning/error events as vertical dashed lines under the series.
  function drawMarks(ctx, area, g) {
    ctx.save();
    ctx.setLineDash([4, 3]);
    ctx.lineWidth = 1;
    for (const m of S.marks) {
      const x = g.toDomXCoord(m.t);
      if (x < area.x || x > area.x + area.w) continue;
      ctx.strokeStyle = m.colour;
      ctx.beginPath(); ctx.moveTo(x, area.y); ctx.lineTo(x, area.y + area.h); ctx.stroke();
    }
    ctx.restore();
  }

  function createChart(p) {
    const el = document.querySelector('#' + p.id + ' .chart');
    const opts = Object.assign({
      labels: ['t'].concat(p.labels()), colors: p.colours(), series: p.series ? p.series() : {},
      labelsDiv: document.querySelector('#' + p.id + ' .legend'), legend: 'always',
      legendFormatter: (data) => legendHTML(p, data),
      strokeWidth: 1.3, gridLineColor: '#262c34', axisLineColor: '#3a424c', axisLabelFontSize: 10,
      xRangePad: 2, yRangePad: 6, digitsAfterDecimal: 3, labelsSeparateLines: false,
      xAxisHeight: 18, yAxisLabelWidth: 42,
      axes: { x: { valueFormatter: (t) => 't ' + t.toFixed(2) + ' s', pixelsPerLabel: 40 } },
      underlayCallback: drawMarks, drawCallback: () => placeCursor(p),
    }, p.opts || {});
    p.chart = new Dygraph(el, decimated(p.rows), opts);
    p.cursor = document.createElement('div');
    p.cursor.className = 'cursor-line hidden';
    el.appendChild(p.cursor);
  }

  // A one-line legend that fits beside the plot title: the series names in their colours, or,
  // under the mouse, the time and each value in its series' colour. Labels are ours, values numbers.
  function legendHTML(p, data) {
    const span = (s, text) => '<span style="color:' + s.color + '">' + text + '</span>';
    if (data.x == null) {
      return data.series.map((s) => {
        const name = p.legendName ? p.legendName(s.label) : s.labelHTML;
        return name === null ? '' : span(s, p.legendName ? name : '&#9644; ' + name);
      }).join(' ');
    }
    return data.xHTML + ' ' + data.series.map((s) => span(s, s.yHTML === undefined ? '–' : s.yHTML)).join(' ');
  }

  function renderPlots() {
    if (!S.plotsDirty || typeof Dygraph === 'undefined') return;
    S.plotsDirty = false;
    for (const p of PLOTS) {
      const wanted = !p.needs || p.needs();
      if (p.id === 'plot-can') {
        document.querySelector('#plot-can .no-data').classList.toggle('hidden', wanted || !S.frames.length);
      }
      if (!wanted || p.rows.length === 0) continue;
      try {
        if (!p.chart) createChart(p);
        else p.chart.updateOptions({ file: decimated(p.rows) });
      } catch (e) {
        console.error('plot ' + p.id, e);
      }
    }
  }

  // At most PLOT_POINTS_MAX rows a plot (every k-th, the last always): a plot is a few hundred
  // pixels wide, and redrawing 30 000 rows six times costs the browser a core.
  const PLOT_POINTS_MAX = 1000;
  function decimated(rows) {
    const k = Math.ceil(rows.length / PLOT_POINTS_MAX);
    if (k <= 1) return rows;
    const out = [];
    for (let i = (rows.length - 1) % k; i < rows.length; i += k) out.push(rows[i]);
    return out;
  }

  // Recorded mode: a cheap DOM line at the cursor instead of redrawing every chart per frame.
  function placeCursor(p) {
    if (!p.cursor || !p.chart) return;
    if (!isRecorded()) { p.cursor.classList.add('hidden'); return; }
    const area = p.chart.getArea(), x = p.chart.toDomXCoord(S.cursorT);
    const inside = x >= area.x && x <= area.x + area.w;
    p.cursor.classList.toggle('hidden', !inside);
    p.cursor.style.left = x + 'px';
    p.cursor.style.top = area.y + 'px';
    p.cursor.style.height = area.h + 'px';
  }

  // ---------------------------------------------------------------- 3D view (three.js), 2D fallback

  function rotate(q, v) {  // v rotated by unit quaternion q = [w, x, y, z]
    const [w, x, y, z] = q, [a, b, c] = v;
    const tx = 2 * (y * c - z * b), ty = 2 * (z * a - x * c), tz = 2 * (x * b - y * a);
    return [a + w * tx + y * tz - z * ty, b + w * ty + z * tx - x * tz, c + w * tz + x * ty - y * tx];
  }

  function webglAvailable() {
    try {
      const c = document.createElement('canvas');
      return !!(window.WebGLRenderingContext && (c.getContext('webgl') || c.getContext('experimental-webgl')));
    } catch (e) { return false; }
  }

  // The camera orbits the vehicle: drag to turn, wheel to zoom. Shared by both renderers.
  const orbit = { az: -2.3, el: 0.45, dist: 2.4 };
  function attachOrbit(el) {
    let drag = null;
    el.addEventListener('mousedown', (e) => { drag = { x: e.clientX, y: e.clientY }; });
    window.addEventListener('mouseup', () => { drag = null; });
    window.addEventListener('mousemove', (e) => {
      if (!drag) return;
      orbit.az -= (e.clientX - drag.x) * 0.01;
      orbit.el = Math.max(-0.2, Math.min(1.5, orbit.el + (e.clientY - drag.y) * 0.01));
      drag = { x: e.clientX, y: e.clientY };
      orbit.moved = true;
    });
    el.addEventListener('wheel', (e) => {
      e.preventDefault();
      orbit.dist = Math.max(0.5, Math.min(50, orbit.dist * (e.deltaY > 0 ? 1.1 : 1 / 1.1)));
      orbit.moved = true;
    }, { passive: false });
  }

  function rotorRadius(rotors) {
    const arms = rotors.map((r) => Math.hypot(r.p_B_m[0], r.p_B_m[1], r.p_B_m[2]));
    const mean = arms.reduce((a, b) => a + b, 0) / Math.max(1, arms.length);
    return Math.max(0.03, 0.4 * (mean || 0.25));
  }

  function initScene3D(el, run) {
    const renderer = new THREE.WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setClearColor(0x0d1014);
    el.appendChild(renderer.domElement);
    const scene = new THREE.Scene();
    const camera = new THREE.PerspectiveCamera(50, 1, 0.02, 500);
    camera.up.set(0, 0, 1);  // the world frame is z-up
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 0.8);
    sun.position.set(3, -4, 8);
    scene.add(sun);
    // A 10 m ground grid that follows the vehicle in whole cells (so it looks fixed to the
    // world). Not one huge grid: lines reaching far behind the camera get lost (seen with
    // SwiftShader).
    const grid = new THREE.GridHelper(GRID_SIZE_M, GRID_SIZE_M / GRID_STEP_M, 0x3a4450, 0x3a4450);
    grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; the ground is x-y here
    scene.add(grid);
    scene.add(new THREE.AxesHelper(0.5));

    const ref = run.reference_W_m || [0, 0, 0];
    const refMarker = new THREE.Mesh(new THREE.OctahedronGeometry(0.05),
      new THREE.MeshBasicMaterial({ color: 0x2fbf71, wireframe: true }));
    refMarker.position.set(ref[0], ref[1], ref[2]);
    scene.add(refMarker);
    scene.add(line([[ref[0], ref[1], 0], ref], 0x2fbf71, 0.35));

    const vehicle = new THREE.Group();
    const grey = new THREE.MeshLambertMaterial({ color: 0x59626e });
    vehicle.add(new THREE.Mesh(new THREE.BoxGeometry(0.12, 0.12, 0.05), grey));
    const nose = new THREE.Mesh(new THREE.BoxGeometry(0.05, 0.03, 0.03), new THREE.MeshLambertMaterial({ color: 0xe5484d }));
    nose.position.set(0.085, 0, 0);  // body x axis: the front
    vehicle.add(nose);
    const Y = new THREE.Vector3(0, 1, 0), radius = rotorRadius(run.rotors || []);
    const discs = (run.rotors || []).map((r) => {
      const p = new THREE.Vector3(r.p_B_m[0], r.p_B_m[1], r.p_B_m[2]);
      const arm = new THREE.Mesh(new THREE.CylinderGeometry(0.008, 0.008, p.length(), 6), grey);
      arm.quaternion.setFromUnitVectors(Y, p.clone().normalize());
      arm.position.copy(p).multiplyScalar(0.5);
      vehicle.add(arm);
      const axis = new THREE.Vector3().fromArray(r.axis_B || [0, 0, 1]).normalize();
      const disc = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 0.01, 28),
        new THREE.MeshLambertMaterial({ color: ROTOR_COLOUR.ok, transparent: true, opacity: 0.85 }));
      disc.quaternion.setFromUnitVectors(Y, axis);  // cylinders are built along y
      disc.position.copy(p);
      vehicle.add(disc);
      return disc;
    });
    vehicle.visible = false;
    scene.add(vehicle);

    const trailPos = new Float32Array(TRAIL_FRAMES * 3);
    const trailGeom = new THREE.BufferGeometry();
    trailGeom.setAttribute('position', new THREE.BufferAttribute(trailPos, 3));
    const trail = new THREE.Line(trailGeom, new THREE.LineBasicMaterial({ color: 0x4aa8ff }));
    trail.frustumCulled = false;  // its bounding sphere is never recomputed
    scene.add(trail);
    const drop = line([[0, 0, 0], [0, 0, 1]], 0x7d8794, 0.5);
    drop.frustumCulled = false;
    scene.add(drop);

    attachOrbit(el);
    let w = 0, h = 0;
    function draw(frames, i) {
      if (el.clientWidth !== w || el.clientHeight !== h) {
        w = el.clientWidth; h = el.clientHeight;
        renderer.setSize(w, h, false);
        camera.aspect = w / Math.max(1, h);
        camera.updateProjectionMatrix();
      }
      const f = frames[i];
      const target = f ? f.p_W_m : ref;
      if (f) {
        vehicle.visible = true;
        vehicle.position.set(target[0], target[1], target[2]);
        grid.position.set(Math.round(target[0] / GRID_STEP_M) * GRID_STEP_M, Math.round(target[1] / GRID_STEP_M) * GRID_STEP_M, 0);
        const q = f.q_WB || [1, 0, 0, 0];
        vehicle.quaternion.set(q[1], q[2], q[3], q[0]);  // three.js is (x, y, z, w)
        discs.forEach((d, k) => d.material.color.setHex(ROTOR_COLOUR[rotorState(f, k)]));
        let n = 0;
        for (let k = Math.max(0, i - TRAIL_FRAMES + 1); k <= i; k++, n++) trailPos.set(frames[k].p_W_m, 3 * n);
        trailGeom.setDrawRange(0, n);
        trailGeom.attributes.position.needsUpdate = true;
        const d = drop.geometry.attributes.position;
        d.setXYZ(0, target[0], target[1], 0);
        d.setXYZ(1, target[0], target[1], target[2]);
        d.needsUpdate = true;
      }
      const ce = Math.cos(orbit.el);
      camera.position.set(target[0] + orbit.dist * ce * Math.cos(orbit.az),
        target[1] + orbit.dist * ce * Math.sin(orbit.az), target[2] + orbit.dist * Math.sin(orbit.el));
      camera.lookAt(target[0], target[1], target[2]);
      renderer.render(scene, camera);
    }
    return { kind: 'WebGL', draw };
  }

  function line(points, colour, opacity) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array([].concat.apply([], points)), 3));
    return new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: opacity }));
  }

  // Without WebGL: a top (x-y) and a side (x-z) view on a 2D canvas, centred on the vehicle.
  function initScene2D(el, run) {
    const canvas = document.createElement('canvas');
    el.appendChild(canvas);
    const ctx = canvas.getContext('2d');
    const ref = run.reference_W_m || [0, 0, 0], radius = rotorRadius(run.rotors || []);
    const hex = (c) => '#' + c.toString(16).padStart(6, '0');
    attachOrbit(el);  // only the wheel (zoom) matters here

    function view(x0, w, h, title, ax, centre, frames, i) {
      const s = Math.min(w, h) / (orbit.dist * 0.6), cx = x0 + w / 2, cy = h / 2;
      const P = (p) => [cx + (p[0] - centre[0]) * s, cy - (p[ax] - centre[ax]) * s];
      ctx.save();
      ctx.beginPath(); ctx.rect(x0, 0, w, h); ctx.clip();
      ctx.strokeStyle = '#1f252c'; ctx.lineWidth = 1;
      const step = 0.5, span = w / s / 2 + step, vspan = h / s / 2 + step;
      for (let g = Math.floor((centre[0] - span) / step) * step; g < centre[0] + span; g += step) {
        const x = P([g, 0, 0])[0]; ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, h); ctx.stroke();
      }
      for (let g = Math.floor((centre[ax] - vspan) / step) * step; g < centre[ax] + vspan; g += step) {
        const y = P([0, g, g])[1]; ctx.beginPath(); ctx.moveTo(x0, y); ctx.lineTo(x0 + w, y); ctx.stroke();
      }
      if (ax === 2) {  // ground
        const y = P([0, 0, 0])[1];
        ctx.strokeStyle = '#3a4450'; ctx.beginPath(); ctx.moveTo(x0, y); ctx.lineTo(x0 + w, y); ctx.stroke();
      }
      const r = P(ref);
      ctx.strokeStyle = '#2fbf71';
      ctx.beginPath(); ctx.moveTo(r[0] - 6, r[1]); ctx.lineTo(r[0] + 6, r[1]); ctx.moveTo(r[0], r[1] - 6); ctx.lineTo(r[0], r[1] + 6); ctx.stroke();
      const f = frames[i];
      if (f) {
        ctx.strokeStyle = '#4aa8ff'; ctx.beginPath();
        for (let k = Math.max(0, i - TRAIL_FRAMES + 1); k <= i; k++) {
          const q = P(frames[k].p_W_m);
          if (k === Math.max(0, i - TRAIL_FRAMES + 1)) ctx.moveTo(q[0], q[1]); else ctx.lineTo(q[0], q[1]);
        }
        ctx.stroke();
        const c = P(f.p_W_m), q = f.q_WB || [1, 0, 0, 0];
        (run.rotors || []).forEach((rot, k) => {
          const wp = rotate(q, rot.p_B_m).map((v, j) => v + f.p_W_m[j]), p = P(wp);
          ctx.strokeStyle = '#59626e'; ctx.lineWidth = 3;
          ctx.beginPath(); ctx.moveTo(c[0], c[1]); ctx.lineTo(p[0], p[1]); ctx.stroke();
          ctx.fillStyle = hex(ROTOR_COLOUR[rotorState(f, k)]); ctx.globalAlpha = 0.8;
          ctx.beginPath(); ctx.arc(p[0], p[1], Math.max(3, radius * s), 0, 2 * Math.PI); ctx.fill();
          ctx.globalAlpha = 1;
        });
        const nose = P(rotate(q, [0.12, 0, 0]).map((v, j) => v + f.p_W_m[j]));
        ctx.strokeStyle = '#e5484d'; ctx.lineWidth = 2;
        ctx.beginPath(); ctx.moveTo(c[0], c[1]); ctx.lineTo(nose[0], nose[1]); ctx.stroke();
      }
      ctx.fillStyle = '#7d8794'; ctx.font = '11px sans-serif';
      ctx.fillText(title, x0 + 6, 14);
      ctx.restore();
    }

    function draw(frames, i) {
      const dpr = window.devicePixelRatio || 1, w = el.clientWidth, h = el.clientHeight;
      if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
        canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
      }
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.fillStyle = '#0d1014'; ctx.fillRect(0, 0, w, h);
      const centre = frames[i] ? frames[i].p_W_m : ref;
      view(0, w / 2, h, 'top (x right, y up)', 1, centre, frames, i);
      view(w / 2, w / 2, h, 'side (x right, z up)', 2, centre, frames, i);
      ctx.strokeStyle = '#2a3038'; ctx.beginPath(); ctx.moveTo(w / 2, 0); ctx.lineTo(w / 2, h); ctx.stroke();
    }
    return { kind: '2D: WebGL unavailable', draw };
  }

  function initScene(run) {
    const el = $('scene');
    if (typeof THREE !== 'undefined' && webglAvailable()) {
      try { return initScene3D(el, run); } catch (e) { console.warn('WebGL view failed, using the 2D view:', e); }
    }
    el.textContent = '';  // a canvas that failed to get WebGL may be left behind
    return initScene2D(el, run);
  }

  // ---------------------------------------------------------------- playback (recorded mode)

  function seek(t) {
    if (!isRecorded()) return false;
    t = Number(t);
    if (!isFinite(t)) return false;
    S.cursorT = Math.max(0, Math.min(S.tEnd, t));
    $('seek').value = S.cursorT.toFixed(2);
    $('cursor-time').textContent = S.cursorT.toFixed(2) + ' s';
    for (const p of PLOTS) placeCursor(p);
    showFrame();
    return true;
  }

  function setPlaying(on) {
    if (on && S.cursorT >= S.tEnd) seek(0);  // play at the end: from the start again
    S.playing = on;
    S.lastTick = null;
    const b = $('play');
    b.dataset.playing = on ? 'true' : 'false';
    b.innerHTML = on ? '&#10074;&#10074; Pause' : '&#9654; Play';
  }

  function advancePlayback(now) {
    if (!S.playing) return;
    if (S.lastTick !== null) {
      // Simulated time advances at `speed` times real time; cap the step after a stalled tab.
      const dt = Math.min(0.25, (now - S.lastTick) / 1000);
      seek(S.cursorT + dt * S.speed);
      if (S.cursorT >= S.tEnd) setPlaying(false);
    }
    S.lastTick = now;
  }

  function initControls() {
    $('play').addEventListener('click', () => setPlaying(!S.playing));
    $('seek').addEventListener('input', (e) => seek(parseFloat(e.target.value)));
    $('speed').addEventListener('change', (e) => { S.speed = parseFloat(e.target.value) || 1; });
    $('events').addEventListener('click', (e) => {
      const el = e.target.closest('.event');
      if (el && el.dataset.t !== '') seek(Number(el.dataset.t));
    });
    document.addEventListener('keydown', (e) => {
      if (e.code === 'Space' && isRecorded() && !/INPUT|SELECT|BUTTON/.test(e.target.tagName)) {
        e.preventDefault();
        setPlaying(!S.playing);
      }
    });
    window.addEventListener('resize', () => {
      for (const p of PLOTS) if (p.chart) { try { p.chart.resize(); } catch (e) { /* redrawn later */ } }
    });
  }

  // ---------------------------------------------------------------- start

  let scene = null;
  // Drawn only when the shown frame or the camera changed, at most 10 times a second: the
  // browser often shares the machine's cores with the run (software WebGL costs CPU).
  const DRAW_INTERVAL_MS = 100;
  const drawn = { index: -1, at: 0 };
  function animate(now) {
    requestAnimationFrame(animate);
    const i = shownIndex();
    if ((i === drawn.index && !orbit.moved) || now - drawn.at < DRAW_INTERVAL_MS) return;
    drawn.index = i;
    drawn.at = now;
    orbit.moved = false;
    try {
      showFrame();
      if (scene) scene.draw(S.frames, i);
    } catch (e) {
      // One bad frame must not stop the loop; log it once.
      if (!animate.logged) { animate.logged = true; console.error('view: draw failed', e); }
    }
  }

  function startLive() {
    every('status', 250, async () => {
      showStatus(await getJSON('/api/status'));
      if (S.status.state === 'ended' && !S.finishing) finishLive();
    });
    every('frames', 250, async () => (S.framesStopped ? STOP : pullFrames()));
    every('events', 500, async () => (S.framesStopped ? STOP : pullEvents(false)));
  }

  // The run ended: fetch what is left once more, then the report; status keeps polling.
  async function finishLive() {
    S.finishing = true;
    S.framesStopped = true;
    await retry('final', async () => {
      if (framesPull) await framesPull.catch(() => {});
      await pullFrames();
      await pullEvents(true);
    });
    showConnection();
    await pullReport();
  }

  async function startRecorded() {
    document.body.classList.add('recorded');
    every('status', 1000, async () => showStatus(await getJSON('/api/status')));
    await retry('frames', () => pullFrames());
    await retry('events', () => pullEvents(true));
    const last = S.frames[S.frames.length - 1];
    S.tEnd = last ? last.t : 0;
    const slider = $('seek');
    slider.max = S.tEnd.toFixed(2);
    $('playback').classList.remove('hidden');
    S.plotsDirty = true;
    renderPlots();
    seek(0);
    showConnection();
    await pullReport();
  }

  async function start() {
    buildReadouts();
    initControls();
    requestAnimationFrame(animate);
    // Playback runs on a timer, not in requestAnimationFrame: animation frames are rare or
    // irregular in hidden tabs and headless browsers, timers keep simulated time honest.
    setInterval(() => { try { advancePlayback(performance.now()); } catch (e) { console.error(e); } }, 20);
    setInterval(renderPlots, 1000);  // plots update once a second: redrawing them is the page's largest cost
    // Status answers even before the run is configured; /api/run then answers 503 for a while.
    const run = await retry('init', async () => {
      showStatus(await getJSON('/api/status'));
      return getJSON('/api/run');
    });
    showRun(run);
    try {
      scene = initScene(run);
      $('scene-kind').textContent = '(' + scene.kind + ')';
    } catch (e) {
      console.error('view: no scene', e);
    }
    window.hilView.ready = true;
    if (isRecorded()) await startRecorded(); else startLive();
  }

  window.hilView = { ready: false, frames: () => S.frames, seek: seek };
  start().catch((e) => { noteError('page', e); console.error('view:', e); });
})();
