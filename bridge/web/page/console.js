'use strict';
// hilgate's live web console: /api/config once, then /api/stream (server-sent events: frame, edge, state,
// end). Mutating calls carry the token of the page's own address as Authorization: Bearer.
(function () {
  const token = new URLSearchParams(location.search).get('token') || '';
  const HEALTH = ['OK', 'SUSPECT', 'FAILED'];
  const COLOURS = ['#4caf50', '#f2c200', '#e53935'];
  // The plots take every 8th stream frame (2.5 Hz: 1500 points per 10 minutes, ~3.5 per pixel of a plot); the
  // table and the health strip take every frame.
  const PLOT_EVERY = 8;
  let config = null, cap = 3000, lastTable = 0, sortKey = 'name', sortUp = true, frames = 0;
  const params = [];      // per parameter: latest values, plot data, graphs
  const graphs = [];      // every graph, redrawn round-robin
  let redrawAt = 0, prevBuses = null, ended = false;
  const $ = (s) => document.querySelector(s);
  const el = (tag, cls, text) => { const e = document.createElement(tag); if (cls) e.className = cls; if (text !== undefined) e.textContent = text; return e; };
  const fmt = (v) => v === null || v === undefined || Number.isNaN(v) ? '–' : Math.abs(v) >= 1e5 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(3) : v.toFixed(Math.abs(v) >= 100 ? 1 : 3);
  const none = (v) => v === null || v === undefined || Number.isNaN(v);
  // Latitude and longitude as ctl's status table shows them: positions to 1e-6 degrees, residual and σ in
  // metres on the ground (the frame's metres per degree), in degrees while the latitude is not known yet.
  function cell(p, key) {
    const v = p[key];
    if (!p.position || none(v)) return fmt(v);
    if (key === 'measured' || key === 'reference') return v.toFixed(6);
    if (key === 'residual' || key === 'sigma') return none(p.perDegree) ? v.toFixed(7) : (v * p.perDegree).toFixed(2) + ' m';
    return fmt(v);
  }

  function reasonsText(bits) {
    const out = [];
    for (let i = 0; i < config.reasons.length; ++i) if (bits & (1 << i) && config.reasons[i]) out.push(config.reasons[i]);
    return out.join('+');
  }

  function buildTable() {
    const body = $('#params tbody');
    for (const p of params) {
      const tr = el('tr'); tr.dataset.name = p.name;
      p.cells = {};
      for (const key of ['name', 'measured', 'reference', 'residual', 'sigma', 'ratio', 'health', 'why', 'source', 'publish']) {
        const td = el('td', ['name', 'health', 'why', 'source', 'publish'].includes(key) ? 'text ' + key : key);
        p.cells[key] = td; tr.appendChild(td);
      }
      p.cells.name.textContent = p.name + (p.unit ? ' [' + p.unit + ']' : '');
      p.cells.source.textContent = p.source || '–';
      p.cells.publish.textContent = p.publish.join(', ') || '–';
      p.row = tr; body.appendChild(tr);
    }
    for (const th of document.querySelectorAll('#params th')) th.addEventListener('click', () => {
      sortUp = sortKey === th.dataset.key ? !sortUp : true; sortKey = th.dataset.key; renderTable(true);
    });
    $('#filter').addEventListener('input', () => renderTable(true));
  }

  function value(p, key) {
    switch (key) {
      case 'name': return p.name; case 'why': return p.why; case 'source': return p.source || ''; case 'publish': return p.publish.join(',');
      case 'health': return p.health;
      case 'residual': case 'sigma': return p[key] === null ? -Infinity : p[key] * (p.position && !none(p.perDegree) ? p.perDegree : 1);
      default: return p[key] === null ? -Infinity : p[key];
    }
  }

  function renderTable(reorder) {
    const filter = $('#filter').value.trim().toLowerCase();
    for (const p of params) {
      for (const key of ['measured', 'reference', 'residual', 'sigma', 'ratio']) p.cells[key].textContent = cell(p, key);
      p.cells.health.textContent = p.seen ? HEALTH[p.health] : '–';
      p.cells.health.className = 'text health health-' + (p.seen ? HEALTH[p.health] : 'none');
      p.cells.why.textContent = p.why;
      const text = (p.name + ' ' + p.model + ' ' + (p.source || '') + ' ' + p.publish.join(' ') + ' ' + (p.seen ? HEALTH[p.health] : '') + ' ' + p.why).toLowerCase();
      p.row.hidden = filter !== '' && !text.includes(filter);
      p.card.hidden = p.row.hidden;
    }
    if (!reorder) return;
    const sorted = params.slice().sort((a, b) => {
      const x = value(a, sortKey), y = value(b, sortKey);
      return (x < y ? -1 : x > y ? 1 : 0) * (sortUp ? 1 : -1);
    });
    const body = $('#params tbody');
    for (const p of sorted) body.appendChild(p.row);
  }

  function healthStrip(p) {
    return (ctx, area, g) => {
      const d = p.healthRows, h = 6, y = area.y + area.h - h;
      for (let i = 0; i < d.length; ++i) {
        const x0 = g.toDomXCoord(d[i][0]), x1 = i + 1 < d.length ? g.toDomXCoord(d[i + 1][0]) : area.x + area.w;
        ctx.fillStyle = COLOURS[d[i][1]];
        ctx.fillRect(Math.max(x0, area.x), y, Math.max(1, Math.min(x1, area.x + area.w) - Math.max(x0, area.x)), h);
      }
    };
  }

  function buildPlots() {
    const base = { legend: 'never', drawPoints: false, axisLabelFontSize: 10, rightGap: 4, xRangePad: 0,
                   axes: { y: { axisLabelWidth: 56 }, x: { axisLabelWidth: 40 } } };
    for (const p of params) {
      const card = el('div', 'card'); card.dataset.name = p.name;
      const h = el('h3', null, p.name + ' '); h.appendChild(el('span', null, p.model + ', k = ' + p.k)); card.appendChild(h);
      const divs = [el('div', 'plot'), el('div', 'plot small'), el('div', 'plot small')];
      for (const d of divs) card.appendChild(d);
      $('#plots').appendChild(card); p.card = card; p.inView = false;
      p.graphs = [
        new Dygraph(divs[0], [[0, null, null]], Object.assign({}, base, { labels: ['t', 'measured', 'reference ± kσ'], customBars: true, colors: ['#1f5fbf', '#888'] })),
        new Dygraph(divs[1], [[0, null, null, null]], Object.assign({}, base, { labels: ['t', 'residual', '+kσ', '−kσ'], colors: ['#1f5fbf', '#bbb', '#bbb'] })),
        new Dygraph(divs[2], [[0, null, null]], Object.assign({}, base, { labels: ['t', 'ratio', '1'], colors: ['#8e24aa', '#e53935'], underlayCallback: healthStrip(p) })),
      ];
      p.graphs.forEach((g, i) => graphs.push({ g, p, i, div: divs[i] }));
    }
    // Only graphs on screen are redrawn: one scrolled into view catches up on its next turn.
    const seen = new IntersectionObserver((entries) => {
      for (const e of entries) params.find((p) => p.card === e.target).inView = e.isIntersecting;
    }, { rootMargin: '100px' });
    for (const p of params) seen.observe(p.card);
  }

  function trim(a) { if (a.length > cap + 100) a.splice(0, a.length - cap); }

  // What a graph draws: per two pixel columns, the rows with the lowest and the highest value (peaks stay),
  // in time order; a redraw's cost grows faster than its points (dygraphs on a 2-vCPU VM: 1,500 points 17 ms,
  // 400 points 2.5 ms). Zoomed, the window shown is thinned on its own, so zooming in still shows detail.
  function thin(rows, from, to, buckets, out) {
    const n = to - from;
    if (n <= 2 * buckets) { for (let i = from; i < to; ++i) out.push(rows[i]); return; }
    const at = (r) => { const v = Array.isArray(r[1]) ? r[1][1] : r[1]; return v === null ? NaN : v; };
    for (let b = 0; b < buckets; ++b) {
      const lo = from + Math.floor(b * n / buckets), hi = from + Math.floor((b + 1) * n / buckets);
      let min = -1, max = -1;
      for (let i = lo; i < hi; ++i) {
        const v = at(rows[i]);
        if (Number.isNaN(v)) continue;
        if (min < 0 || v < at(rows[min])) min = i;
        if (max < 0 || v > at(rows[max])) max = i;
      }
      if (min < 0) { out.push(rows[lo]); continue; }  // all null: the gap stays
      out.push(rows[Math.min(min, max)]);
      if (max !== min) out.push(rows[Math.max(min, max)]);
    }
  }
  function shown(g, rows, width) {
    const buckets = Math.max(50, Math.floor(width / 2)), out = [];
    if (!g.isZoomed('x') || rows.length === 0) { thin(rows, 0, rows.length, buckets, out); return out; }
    const [x0, x1] = g.xAxisRange();
    let a = 0; while (a < rows.length && rows[a][0] < x0) ++a;
    let b = a; while (b < rows.length && rows[b][0] <= x1) ++b;
    thin(rows, 0, a, buckets, out); thin(rows, a, b, buckets, out); thin(rows, b, rows.length, buckets, out);
    return out;
  }

  // One stream frame (public: the browser test feeds synthetic ones to measure the frame rate).
  function onFrame(f) {
    $('#clock').textContent = 't = ' + f.t.toFixed(1) + ' s';
    const plotted = frames++ % PLOT_EVERY === 0;
    f.p.forEach((v, i) => {
      const p = params[i];
      if (!p || !v) return;
      const [m, r, s, res, ratio, h, reasons, perDegree] = v;
      Object.assign(p, { measured: m, reference: r, sigma: s, residual: res, ratio, health: h, why: reasonsText(reasons), seen: true,
                         position: v.length > 7, perDegree });
      const last = p.healthRows[p.healthRows.length - 1];
      if (!last || last[1] !== h) p.healthRows.push([f.t, h]);
      if (p.healthRows.length > 4000) p.healthRows.splice(0, 1000);
      if (!plotted) return;
      const band = r !== null && s !== null ? [r - p.k * s, r, r + p.k * s] : [null, r, null];
      p.rows[0].push([f.t, m === null ? null : [m, m, m], band]);
      p.rows[1].push([f.t, res, s === null ? null : p.k * s, s === null ? null : -p.k * s]);
      p.rows[2].push([f.t, ratio, 1]);
      p.rows.forEach(trim);
      p.dirty = [true, true, true];
    });
  }

  function onState(s) {
    const st = s.status;
    const rows = (sel, list, make) => { const b = $(sel + ' tbody'); b.replaceChildren(...list.map(make)); };
    const tr = (cells) => { const t = el('tr'); for (const c of cells) t.appendChild(el('td', 'text', c === null || c === undefined ? '–' : String(c))); return t; };
    const n = (v) => v === null || v === undefined ? null : Number(v).toFixed(2);
    rows('#faults', s.faults, (f) => { const t = tr([f.name, f.target, f.type, n(f.start_s), f.end_s === null ? '∞' : n(f.end_s), f.active ? 'active' : st.t_s < f.start_s ? 'scheduled' : 'ended']); t.dataset.name = f.name; return t; });
    rows('#detections', s.detections, (d) => { const t = tr([d.name, d.parameter, n(d.start_s), n(d.detected_s), n(d.time_to_detect_s), n(d.recovered_s), d.reasons]); t.dataset.name = d.name; t.dataset.parameter = d.parameter; if (d.detected_s !== null) t.classList.add('detected'); return t; });
    $('#false-alarms').textContent = s.false_alarms.length ? 'False alarms: ' + s.false_alarms.map((a) => a.parameter + ' at ' + n(a.t_s) + ' s (' + a.reasons + ')').join(', ') : 'No false alarm.';
    const now = performance.now() / 1000;
    const counts = {};
    rows('#buses', st.buses, (b) => {
      const parts = [];
      let shown = 0;
      for (const [k, v] of Object.entries(b)) {
        if (k === 'name' || k === 'kind' || typeof v !== 'number') continue;
        // As the terminal table: the first two counters always, the others once they are not zero.
        if (shown++ >= 2 && v === 0) continue;
        const before = prevBuses ? prevBuses.counts[b.name + '/' + k] : undefined;
        const rate = before !== undefined ? (v - before) / (now - prevBuses.at) : null;
        counts[b.name + '/' + k] = v;
        parts.push(k + ' ' + v + (rate !== null ? ' (' + rate.toFixed(rate >= 10 ? 0 : 1) + ')' : ''));
      }
      return tr([b.name, b.kind, parts.join(' · ')]);
    });
    prevBuses = { at: now, counts };
    rows('#stimuli', st.stimuli, (d) => tr([d.name + ' (' + d.profile + ')', d.state + (d.why ? ': ' + d.why : ''), d.quantities.map((q) => q.name + ' ' + q.settle).join(', ')]));
    if (!ended) setVerdict(s.verdict + ' so far', s.verdict);
  }

  function setVerdict(text, cls) { const v = $('#verdict'); v.textContent = text; v.className = cls; }

  function frameLoop() {
    const now = performance.now();
    if (now - lastTable > 200) { renderTable(false); lastTable = now; }
    // Graphs on screen redrawn round-robin, each at most once a second, one per animation frame: the page
    // stays responsive with 54 graphs of 10 minutes, and a graph shows new data within a second or so.
    for (let tries = 0; tries < graphs.length; ++tries) {
      const item = graphs[redrawAt++ % graphs.length];
      if (!item.p.dirty || !item.p.dirty[item.i] || !item.p.inView || now - (item.at || 0) < 1000) continue;
      item.p.dirty[item.i] = false;
      item.at = now;
      item.g.updateOptions({ file: shown(item.g, item.p.rows[item.i], item.div.clientWidth) });
      break;
    }
    requestAnimationFrame(frameLoop);
  }

  async function call(path, body) {
    const res = await fetch(path, { method: 'POST', headers: { 'Authorization': 'Bearer ' + token, 'Content-Type': 'text/plain' }, body });
    const text = await res.text();
    let reply = null; try { reply = JSON.parse(text); } catch (e) { /* not JSON */ }
    const out = $('#inject-result');
    if (res.ok) { out.className = 'ok'; out.textContent = path.endsWith('clear') ? 'cleared ' + reply.cleared : 'injected at t = ' + reply.t_s.toFixed(2) + ' s'; }
    else { out.className = 'error'; out.textContent = res.status + ': ' + (reply && reply.error ? reply.error : text); }
  }

  function buildFaultPanel() {
    const types = $('#f-type');
    for (const t of config.fault_types) types.appendChild(el('option', null, t));
    for (const p of params) { const o = el('option'); o.value = p.model; $('#targets').appendChild(o); }
    $('#inject-form').addEventListener('submit', (ev) => {
      ev.preventDefault();
      const parts = ['target=' + $('#f-target').value.trim(), 'type=' + types.value];
      if ($('#f-value').value.trim()) parts.push('value=' + $('#f-value').value.trim());
      if ($('#f-for').value.trim()) parts.push('for_s=' + $('#f-for').value.trim());
      if ($('#f-extra').value.trim()) parts.push($('#f-extra').value.trim());
      call('/api/inject', parts.join(' '));
    });
    $('#clear').addEventListener('click', () => call('/api/clear', ''));
  }

  function connect() {
    const es = new EventSource('/api/stream');
    es.onopen = () => { $('#link').textContent = 'live'; $('#link').className = 'link-live'; };
    es.addEventListener('frame', (e) => onFrame(JSON.parse(e.data)));
    es.addEventListener('state', (e) => onState(JSON.parse(e.data)));
    es.addEventListener('end', (e) => {
      const end = JSON.parse(e.data); ended = true;
      setVerdict('run ended: ' + end.verdict, end.verdict);
      if (end.state) onState(end.state);
      setVerdict('run ended: ' + end.verdict, end.verdict);
    });
    es.onerror = () => {
      $('#link').textContent = ended ? 'run ended' : 'reconnecting';
      $('#link').className = ended ? 'link-ended' : 'link-wait';
      if (ended) es.close();
    };
  }

  async function main() {
    config = await (await fetch('/api/config')).json();
    cap = Math.round(config.history_s * config.stream_hz / PLOT_EVERY);
    $('#bench').textContent = config.bench;
    for (const c of config.parameters)
      params.push(Object.assign({}, c, { measured: null, reference: null, residual: null, sigma: null, ratio: null, health: 0, why: '', seen: false, rows: [[], [], []], healthRows: [] }));
    buildTable(); buildPlots(); buildFaultPanel(); renderTable(true);
    connect();
    requestAnimationFrame(frameLoop);
  }

  // Frames per second over `ms`, counted with requestAnimationFrame (the browser test reports it).
  function measureFps(ms) {
    return new Promise((resolve) => {
      let n = 0; const t0 = performance.now();
      const tick = (t) => { ++n; if (t - t0 < ms) requestAnimationFrame(tick); else resolve(n * 1000 / (t - t0)); };
      requestAnimationFrame(tick);
    });
  }
  window.hilgateConsole = { onFrame, measureFps, params: () => params.length, points: () => params[0].rows[0].length };
  document.addEventListener('DOMContentLoaded', main);
})();
