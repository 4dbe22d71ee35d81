// The replay player (replay_player.hpp). Plain ES2017 and canvas 2D, no library: it must run
// from a file:// page in Chromium and Firefox with nothing fetched.
#include "replay_player.hpp"

namespace unstuck::render {

const char* replay_player_style() {
  return R"CSS(
body { font: 14px/1.4 system-ui, -apple-system, "DejaVu Sans", sans-serif; margin: 16px;
       color: #222; background: #fff; }
h1 { font-size: 20px; margin: 0 0 8px; }
h2 { font-size: 15px; margin: 4px 0; }
.panels { display: flex; flex-wrap: wrap; gap: 12px; }
.panel { flex: 1 1 0; min-width: 240px; }
canvas.arena { display: block; border: 1px solid #ccc; background: #fff; }
.outcome { color: #444; margin: 2px 0; }
.controls { display: flex; flex-wrap: wrap; align-items: center; gap: 8px; margin: 10px 0;
            position: sticky; top: 0; background: #fff; padding: 4px 0; z-index: 1; }
.controls button { min-width: 36px; padding: 3px 8px; font-size: 14px; }
#step-text { font-variant-numeric: tabular-nums; min-width: 26em; }
canvas.timeline { display: block; width: 100%; border: 1px solid #ddd; cursor: crosshair;
                  touch-action: none; }
.timeline-title { margin: 8px 0 2px; font-weight: 600; }
.marks { max-height: 9em; overflow: auto; font-size: 12px; margin: 4px 0; }
.marks button { font-size: 12px; margin: 1px; padding: 0 4px; border: 1px solid #ccc;
                background: #f8f8f8; cursor: pointer; }
.legend span { display: inline-block; margin-right: 14px; }
.legend i { display: inline-block; width: 18px; height: 4px; vertical-align: middle;
            margin-right: 4px; }
pre { background: #f4f4f4; padding: 6px 8px; overflow-x: auto; white-space: pre-wrap;
      word-break: break-all; margin: 4px 0; }
.note { color: #555; font-size: 12px; }
)CSS";
}

const char* replay_player_script() {
  return R"JS(
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('replay-data').textContent);
  var S = D.scenario;
  var root = document.getElementById('viewer');

  function bytes(b64) {
    var bin = atob(b64), u = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new DataView(u.buffer);
  }
  function decode(b64, size, get) {
    var v = bytes(b64), n = v.byteLength / size, out = new Float64Array(n);
    for (var i = 0; i < n; i++) out[i] = get(v, i * size);
    return out;
  }
  var f64 = function (v, o) { return v.getFloat64(o, true); };
  var f32 = function (v, o) { return v.getFloat32(o, true); };
  var u32 = function (v, o) { return v.getUint32(o, true); };
  var u16 = function (v, o) { return v.getUint16(o, true); };
  var u8 = function (v, o) { return v.getUint8(o); };

  // The trials' kept samples, decoded.
  var trials = D.trials.map(function (t) {
    var d = decode(t.dstep, 4, u32), steps = new Float64Array(d.length), s = t.first_step;
    for (var i = 0; i < d.length; i++) { s += d[i]; steps[i] = s; }
    var tr = {
      meta: t, steps: steps, n: steps.length,
      x: decode(t.x, 8, f64), y: decode(t.y, 8, f64), h: decode(t.heading, 8, f64),
      stasis: decode(t.stasis, 4, f32), level: decode(t.level, 4, f32),
      gate: decode(t.gate, 4, f32), taste: decode(t.taste, 1, u8), left: decode(t.left, 2, u16),
      action: decode(t.action, 1, u8), bites: [], marks: t.marks
    };
    // Per patch, its bites in step order: [step, size, radius].
    for (var p = 0; p < S.patches.length; p++) tr.bites.push([]);
    t.bites.forEach(function (b) { if (b[1] < S.patches.length) tr.bites[b[1]].push(b); });
    return tr;
  });
  var firstStep = Math.min.apply(null, trials.map(function (t) { return t.meta.first_step; }));
  var lastStep = Math.max.apply(null, trials.map(function (t) { return t.meta.last_step; }));
  var wMax = S.w_max > 0 ? S.w_max : 1;

  function indexAt(t, step) {  // the last kept sample at or before step
    var lo = 0, hi = t.n - 1;
    if (step <= t.steps[0]) return 0;
    if (step >= t.steps[hi]) return hi;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (t.steps[mid] <= step) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function angleLerp(a, b, f) {
    var d = b - a;
    while (d > Math.PI) d -= 2 * Math.PI;
    while (d < -Math.PI) d += 2 * Math.PI;
    return a + d * f;
  }
  // The state drawn at `step`: a kept sample's recorded values, or between two kept samples
  // the pose and levels interpolated linearly (taste, patches and action held).
  function stateAt(t, step) {
    var s = Math.max(t.meta.first_step, Math.min(t.meta.last_step, step));
    var i = indexAt(t, s), exact = t.steps[i] === s, j = exact ? i : Math.min(i + 1, t.n - 1);
    var f = exact || j === i ? 0 : (s - t.steps[i]) / (t.steps[j] - t.steps[i]);
    var lerp = function (a) { return a[i] + (a[j] - a[i]) * f; };
    return {
      step: s, exact: exact, index: i, before: t.steps[i], after: t.steps[j],
      x: exact ? t.x[i] : lerp(t.x), y: exact ? t.y[i] : lerp(t.y),
      heading: exact ? t.h[i] : angleLerp(t.h[i], t.h[j], f),
      stasis: lerp(t.stasis), level: lerp(t.level), gate: lerp(t.gate),
      taste: t.taste[i], left: t.left[i], action: t.action[i]
    };
  }
  function patchesAt(t, step) {
    return S.patches.map(function (p, k) {
      var size = p[2], radius = p[3], list = t.bites[k];
      var lo = 0, hi = list.length - 1, found = -1;
      while (lo <= hi) {
        var mid = (lo + hi) >> 1;
        if (list[mid][0] <= step) { found = mid; lo = mid + 1; } else hi = mid - 1;
      }
      if (found >= 0) { size = list[found][2]; radius = list[found][3]; }
      return { x: p[0], y: p[1], size: size, radius: radius, eaten: found >= 0 && radius <= 0,
               decoy: p[4] === 1 };
    });
  }
  function driverColour(gate) {
    var f = gate / wMax;
    return f >= S.strong_from ? S.colours.strong : f >= S.weak_from ? S.colours.weak
                                                                   : S.colours.chemotaxis;
  }
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function num(v) { return Math.round(v).toLocaleString('en-US'); }

  // ---- layout
  var panels = el('div', { class: 'panels' });
  root.appendChild(panels);
  var controls = el('div', { class: 'controls' });
  var bPlay = el('button', { id: 'play', title: 'play / pause (space)' }, '\u25B6');
  var bHome = el('button', { id: 'home', title: 'first step (Home)' }, '\u21E4');
  var bBack = el('button', { id: 'back', title: 'one step back (\u2190, shift: 100)' }, '\u25C0|');
  var bFwd = el('button', { id: 'forward', title: 'one step on (\u2192, shift: 100)' }, '|\u25B6');
  var bEnd = el('button', { id: 'end', title: 'last step (End)' }, '\u21E5');
  var speedSel = el('select', { id: 'speed', title: 'simulated time per second (\u2191 \u2193)' });
  var speeds = [1, 10, 100, 1000, 10000];
  speeds.forEach(function (v) { speedSel.appendChild(el('option', { value: v }, num(v) + '\u00D7')); });
  var stepText = el('span', { id: 'step-text' });
  var link = el('a', { id: 'step-link', href: '#' }, 'link to this step');
  [bHome, bBack, bPlay, bFwd, bEnd].forEach(function (b) { controls.appendChild(b); });
  controls.appendChild(el('label', { for: 'speed' }, 'speed'));
  controls.appendChild(speedSel);
  controls.appendChild(stepText);
  controls.appendChild(link);
  root.appendChild(controls);

  var legend = el('div', { class: 'legend' });
  [['chemotaxis alone', S.colours.chemotaxis], ['weak injection (gate \u2265 ' + S.weak_from * 100 +
    ' % of w_max)', S.colours.weak], ['strong injection (\u2265 ' + S.strong_from * 100 + ' %)',
    S.colours.strong], ['food patch', S.colours.patch]].forEach(function (l) {
    var s = el('span'); var i = el('i'); i.style.background = l[1];
    s.appendChild(i); s.appendChild(document.createTextNode(l[0])); legend.appendChild(s);
  });
  var timelines = el('div', { class: 'timelines' });
  root.appendChild(timelines);
  root.appendChild(legend);

  var ROW = 34, TOP = 16, LEFT = 74, RIGHT = 10;
  var rows = function (t) {
    return [['\u03C3', t.stasis, 1], [t.meta.level_name, t.level, 1],
      ['gate/w_max', t.gate, Math.max(1, maxOf(t.gate) / wMax), wMax], ['taste', t.taste, 1],
      ['patches left', t.left, Math.max(1, S.patches.length)]];
  };
  function maxOf(a) { var m = 0; for (var i = 0; i < a.length; i++) if (a[i] > m) m = a[i]; return m; }
  var markColour = { 'meal': S.colours.patch, 'gate-open': S.colours.strong,
    'gate-shut': S.colours.chemotaxis, 'rung': '#cc79a7', 'verdict': '#000' };

  trials.forEach(function (t, k) {
    var panel = el('div', { class: 'panel' });
    panel.appendChild(el('h2', { style: 'color:' + t.meta.colour }, t.meta.title));
    t.arena = el('canvas', { class: 'arena', id: 'arena-' + k });
    panel.appendChild(t.arena);
    panel.appendChild(el('p', { class: 'outcome' }, t.meta.outcome));
    t.readout = el('p', { class: 'outcome readout', id: 'readout-' + k });
    panel.appendChild(t.readout);
    panels.appendChild(panel);
    timelines.appendChild(el('div', { class: 'timeline-title' }, t.meta.title));
    t.timeline = el('canvas', { class: 'timeline', id: 'timeline-' + k });
    timelines.appendChild(t.timeline);
    var marks = el('div', { class: 'marks', id: 'marks-' + k });
    t.meta.marks.slice(0, 300).forEach(function (m) {
      var b = el('button', { 'data-step': m[0], 'data-kind': m[1] }, 'step ' + num(m[0]) + ': ' + m[2]);
      b.style.borderLeft = '4px solid ' + (markColour[m[1]] || '#888');
      b.addEventListener('click', function () { pause(); seek(m[0]); b.blur(); });
      marks.appendChild(b);
    });
    if (t.meta.marks.length > 300)
      marks.appendChild(el('span', {}, ' \u2026 and ' + (t.meta.marks.length - 300) + ' more (on the timeline)'));
    timelines.appendChild(marks);
  });

  var about = el('div', { class: 'about' });
  about.appendChild(el('h2', {}, 'How it was made'));
  about.appendChild(el('p', {}, 'This page (scenario: ' + D.scenario_label + '):'));
  about.appendChild(el('pre', { id: 'command' }, D.command));
  trials.forEach(function (t) {
    if (t.meta.run_command) {
      about.appendChild(el('p', {}, t.meta.title + ', again in the terminal (its trace: add --trace FILE.csv):'));
      about.appendChild(el('pre', { class: 'run-command' }, t.meta.run_command));
    }
    var m = t.meta;
    about.appendChild(el('p', { class: 'note' }, m.title + ': ' + num(m.recorded) + ' steps recorded, ' +
      num(m.kept) + ' kept in this page: every step within ' + m.thin_window +
      ' steps of a mark and while eating, elsewhere every ' + num(m.thin_stride) +
      (m.thin_stride === 1 ? 'st' : 'th') + ' step; between kept steps the body and levels are ' +
      'interpolated.'));
  });
  root.appendChild(about);

  // ---- sizes
  var arenaScale = 1, dpr = window.devicePixelRatio || 1;
  function sizeCanvas(c, w, h) {
    c.style.width = w + 'px'; c.style.height = h + 'px';
    c.width = Math.round(w * dpr); c.height = Math.round(h * dpr);
    var ctx = c.getContext('2d'); ctx.setTransform(dpr, 0, 0, dpr, 0, 0); return ctx;
  }
  function layout() {
    dpr = window.devicePixelRatio || 1;
    var avail = panels.clientWidth || 720;
    var w = Math.max(200, Math.min(720, (avail - 12 * (trials.length - 1)) / trials.length - 2));
    arenaScale = w / S.width;
    trials.forEach(function (t) {
      t.ctx = sizeCanvas(t.arena, w, S.height * arenaScale);
      t.faint = drawFaintPath(t, w, S.height * arenaScale);
      var tw = Math.max(300, timelines.clientWidth - 2);
      t.tctx = sizeCanvas(t.timeline, tw, TOP + ROW * 5 + 4);
      t.tw = tw;
      t.tbase = drawTimelineBase(t, tw);
    });
    dirty = true;
  }
  function stepToX(t, step) {
    var span = Math.max(1, lastStep - firstStep);
    return LEFT + (step - firstStep) / span * (t.tw - LEFT - RIGHT);
  }
  function xToStep(t, x) {
    var span = Math.max(1, lastStep - firstStep);
    var f = (x - LEFT) / (t.tw - LEFT - RIGHT);
    return Math.round(firstStep + Math.max(0, Math.min(1, f)) * span);
  }

  // ---- drawing
  function offscreen(w, h) {
    var c = document.createElement('canvas');
    c.width = Math.round(w * dpr); c.height = Math.round(h * dpr);
    var ctx = c.getContext('2d'); ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { canvas: c, ctx: ctx };
  }
  function drawFaintPath(t, w, h) {
    var o = offscreen(w, h), ctx = o.ctx, s = arenaScale;
    ctx.globalAlpha = 0.12; ctx.lineWidth = 1; ctx.strokeStyle = '#555';
    ctx.beginPath();
    for (var i = 0; i < t.n; i++) {
      if (i === 0) ctx.moveTo(t.x[i] * s, t.y[i] * s); else ctx.lineTo(t.x[i] * s, t.y[i] * s);
    }
    ctx.stroke();
    return o.canvas;
  }
  function drawTimelineBase(t, w) {
    var o = offscreen(w, TOP + ROW * 5 + 4), ctx = o.ctx, rs = rows(t);
    ctx.font = '11px sans-serif'; ctx.textBaseline = 'middle';
    if (t.meta.window_from >= 0) {
      var x0 = stepToX(t, t.meta.window_from), x1 = stepToX(t, t.meta.last_step);
      ctx.fillStyle = 'rgba(0,0,0,0.06)'; ctx.fillRect(x0, TOP, Math.max(1, x1 - x0), ROW * 5);
    }
    rs.forEach(function (r, k) {
      var top = TOP + ROW * k, bottom = top + ROW - 4, scale = r[3] || 1;
      ctx.fillStyle = '#333'; ctx.fillText(r[0], 4, top + ROW / 2);
      ctx.strokeStyle = '#e4e4e4'; ctx.beginPath(); ctx.moveTo(LEFT, bottom + 0.5);
      ctx.lineTo(w - RIGHT, bottom + 0.5); ctx.stroke();
      ctx.strokeStyle = k === 2 ? S.colours.strong : k === 4 ? S.colours.patch : t.meta.colour;
      ctx.lineWidth = 1.2; ctx.beginPath();
      var a = r[1], top2 = top + 3;
      for (var i = 0; i < t.n; i++) {
        var x = stepToX(t, t.steps[i]);
        var y = bottom - Math.max(0, Math.min(1, a[i] / scale / r[2])) * (bottom - top2);
        if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
      }
      ctx.stroke();
    });
    t.meta.marks.forEach(function (m) {
      var x = stepToX(t, m[0]);
      ctx.fillStyle = markColour[m[1]] || '#888';
      ctx.beginPath(); ctx.moveTo(x - 4, 2); ctx.lineTo(x + 4, 2); ctx.lineTo(x, TOP - 3); ctx.fill();
      if (m[1] === 'verdict' || m[1] === 'meal') {
        ctx.globalAlpha = 0.35; ctx.fillRect(x - 0.5, TOP, 1, ROW * 5); ctx.globalAlpha = 1;
      }
    });
    return o.canvas;
  }
  function drawArena(t, st) {
    var ctx = t.ctx, s = arenaScale, W = S.width * s, H = S.height * s;
    ctx.clearRect(0, 0, W, H);
    ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, W, H);
    var r = S.start_region;
    ctx.fillStyle = 'rgba(204,121,167,0.08)'; ctx.fillRect(r[0] * s, r[1] * s, (r[2] - r[0]) * s, (r[3] - r[1]) * s);
    ctx.drawImage(t.faint, 0, 0, W, H);
    patchesAt(t, st.step).forEach(function (p) {
      ctx.beginPath(); ctx.arc(p.x * s, p.y * s, Math.max(p.eaten ? 0 : 1, (p.eaten ? S.patches[0][3] * 0.3 : p.radius) * s), 0, 2 * Math.PI);
      if (p.decoy) { ctx.strokeStyle = S.colours.patch; ctx.lineWidth = 3; ctx.stroke(); ctx.lineWidth = 1; }
      else if (p.eaten) { ctx.setLineDash([3, 3]); ctx.strokeStyle = S.colours.patch; ctx.stroke(); ctx.setLineDash([]); }
      else { ctx.fillStyle = S.colours.patch; ctx.globalAlpha = 0.75; ctx.fill(); ctx.globalAlpha = 1; }
    });
    ctx.strokeStyle = S.colours.barrier; ctx.lineWidth = 2; ctx.lineCap = 'round';
    S.barriers.forEach(function (b) {
      ctx.beginPath(); ctx.moveTo(b[0] * s, b[1] * s); ctx.lineTo(b[2] * s, b[3] * s); ctx.stroke();
    });
    ctx.strokeRect(1, 1, W - 2, H - 2);
    // The trail: the last `trail` steps, fading with age, coloured by the gate.
    var trail = Math.max(3000, Math.round(speed / S.dt * 3)), from = st.step - trail;
    var i1 = indexAt(t, st.step), i0 = indexAt(t, from), stride = Math.max(1, Math.ceil((i1 - i0) / 3000));
    // Consecutive segments of one colour and one of 8 shades of age go into one path.
    ctx.lineWidth = 2; ctx.lineCap = 'round'; ctx.lineJoin = 'round';
    var px = t.x[i0] * s, py = t.y[i0] * s, style = null, shade = -1;
    ctx.beginPath(); ctx.moveTo(px, py);
    for (var i = i0 + stride; i <= i1 + stride; i += stride) {
      var last = i > i1, k = Math.min(i, i1);
      var x = (last ? st.x : t.x[k]) * s, y = (last ? st.y : t.y[k]) * s;
      var age = (st.step - (last ? st.step : t.steps[k])) / trail;
      var c = driverColour(t.gate[Math.max(i0, k - stride)]), a = Math.min(7, Math.floor((1 - age) * 8));
      if (c !== style || a !== shade) {
        if (style !== null) ctx.stroke();
        style = c; shade = a; ctx.strokeStyle = c; ctx.globalAlpha = Math.max(0.08, (a + 1) / 8);
        ctx.beginPath(); ctx.moveTo(px, py);
      }
      ctx.lineTo(x, y);
      px = x; py = y;
      if (last) break;
    }
    if (style !== null) ctx.stroke();
    ctx.globalAlpha = 1;
    // The body, its heading and its two chemosensors.
    var bx = st.x * s, by = st.y * s, br = Math.max(3, S.body_radius * s);
    ctx.beginPath(); ctx.arc(bx, by, br, 0, 2 * Math.PI);
    ctx.fillStyle = t.meta.colour; ctx.fill();
    ctx.lineWidth = 1.5; ctx.strokeStyle = '#000'; ctx.stroke();
    // The heading: white across the body (visible on any condition's colour), black beyond.
    var hx = Math.cos(st.heading) * br, hy = Math.sin(st.heading) * br;
    ctx.strokeStyle = '#fff'; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(bx, by); ctx.lineTo(bx + hx, by + hy); ctx.stroke();
    ctx.strokeStyle = '#000'; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(bx + hx, by + hy); ctx.lineTo(bx + hx * 1.6, by + hy * 1.6); ctx.stroke();
    [-1, 1].forEach(function (side) {
      var a = st.heading + side * S.sensor_angle;
      ctx.beginPath(); ctx.arc(bx + Math.cos(a) * br, by + Math.sin(a) * br, Math.max(1.5, br * 0.22), 0, 2 * Math.PI);
      ctx.fillStyle = '#fff'; ctx.fill(); ctx.lineWidth = 1; ctx.stroke();
    });
    t.drawn = { x: st.x, y: st.y, heading: st.heading, canvas_x: bx, canvas_y: by, radius_px: br };
  }
  function drawTimeline(t, st) {
    var ctx = t.tctx, w = t.tw, h = TOP + ROW * 5 + 4;
    ctx.clearRect(0, 0, w, h);
    ctx.drawImage(t.tbase, 0, 0, w, h);
    var x = stepToX(t, st.step);
    ctx.strokeStyle = '#000'; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, h); ctx.stroke();
    t.timeline.setAttribute('data-cursor-x', x.toFixed(2));
  }
  function readout(t, st) {
    t.readout.textContent = '\u03C3 ' + st.stasis.toFixed(3) + '  ' + t.meta.level_name + ' ' +
      st.level.toFixed(3) + '  gate ' + st.gate.toFixed(2) + '  taste ' + st.taste +
      '  patches left ' + st.left + (st.exact ? '' : '  (between kept steps ' + num(st.before) +
      ' and ' + num(st.after) + ')');
  }

  // ---- playing
  var step = firstStep, playing = false, speed = 100, dirty = true, lastTime = null, pos = firstStep;
  (function pickSpeed() {  // the slowest speed that plays the whole replay in 40 s or less
    var span = (lastStep - firstStep) * S.dt;
    speed = speeds[speeds.length - 1];
    for (var i = 0; i < speeds.length; i++) if (span / speeds[i] <= 40) { speed = speeds[i]; break; }
    speedSel.value = String(speed);
  })();
  function seek(n) {
    step = Math.max(firstStep, Math.min(lastStep, Math.round(n)));
    pos = step; dirty = true;
    if (!playing) updateHash();
  }
  function updateHash() {
    var h = '#step=' + step;
    link.setAttribute('href', h);
    if (location.hash !== h) { try { history.replaceState(null, '', h); } catch (e) { /* file: */ } }
  }
  function play() {
    if (step >= lastStep) seek(firstStep);
    playing = true; lastTime = null; bPlay.textContent = '\u275A\u275A'; root.setAttribute('data-playing', '1');
  }
  function pause() {
    playing = false; bPlay.textContent = '\u25B6'; root.setAttribute('data-playing', '0'); updateHash();
  }
  function render() {
    var sts = trials.map(function (t) { return stateAt(t, step); });
    trials.forEach(function (t, k) { drawArena(t, sts[k]); drawTimeline(t, sts[k]); readout(t, sts[k]); });
    stepText.textContent = 'step ' + num(step) + ' of ' + num(lastStep) + '  \u00B7  t = ' +
      (step * S.dt).toLocaleString('en-US', { minimumFractionDigits: 1, maximumFractionDigits: 1 }) + ' s';
    root.setAttribute('data-step', String(step));
    dirty = false;
  }
  function frame(time) {
    if (playing) {
      if (lastTime !== null) {
        pos += Math.min(0.25, (time - lastTime) / 1000) * speed / S.dt;
        var n = Math.min(lastStep, Math.floor(pos));
        if (n !== step) { step = n; dirty = true; }
        if (step >= lastStep) pause();
      }
      lastTime = time;
    }
    if (dirty) render();
    requestAnimationFrame(frame);
  }

  bPlay.addEventListener('click', function () { if (playing) pause(); else play(); bPlay.blur(); });
  bHome.addEventListener('click', function () { pause(); seek(firstStep); bHome.blur(); });
  bEnd.addEventListener('click', function () { pause(); seek(lastStep); bEnd.blur(); });
  bBack.addEventListener('click', function () { pause(); seek(step - 1); bBack.blur(); });
  bFwd.addEventListener('click', function () { pause(); seek(step + 1); bFwd.blur(); });
  speedSel.addEventListener('change', function () { speed = Number(speedSel.value); dirty = true; speedSel.blur(); });
  function setSpeedIndex(d) {
    var i = Math.max(0, Math.min(speeds.length - 1, speeds.indexOf(speed) + d));
    speed = speeds[i]; speedSel.value = String(speed); dirty = true;
  }
  document.addEventListener('keydown', function (e) {
    if (e.target && e.target.tagName === 'SELECT' && (e.key === 'ArrowUp' || e.key === 'ArrowDown')) return;
    var big = e.shiftKey ? 100 : 1, handled = true;
    if (e.key === ' ' || e.key === 'Spacebar') { if (playing) pause(); else play(); }
    else if (e.key === 'ArrowRight') { pause(); seek(step + big); }
    else if (e.key === 'ArrowLeft') { pause(); seek(step - big); }
    else if (e.key === 'ArrowUp') setSpeedIndex(1);
    else if (e.key === 'ArrowDown') setSpeedIndex(-1);
    else if (e.key === 'Home') { pause(); seek(firstStep); }
    else if (e.key === 'End') { pause(); seek(lastStep); }
    else handled = false;
    if (handled) e.preventDefault();
  });
  trials.forEach(function (t) {
    var dragging = false;
    function at(e) { var r = t.timeline.getBoundingClientRect(); seek(xToStep(t, e.clientX - r.left)); }
    t.timeline.addEventListener('pointerdown', function (e) {
      dragging = true; pause(); at(e);
      if (t.timeline.setPointerCapture) t.timeline.setPointerCapture(e.pointerId);
    });
    t.timeline.addEventListener('pointermove', function (e) { if (dragging) at(e); });
    t.timeline.addEventListener('pointerup', function () { dragging = false; updateHash(); });
  });
  function fromHash() {
    var m = /^#step=(\d+)$/.exec(location.hash);
    if (m) { pause(); seek(Number(m[1])); }
  }
  window.addEventListener('hashchange', fromHash);
  window.addEventListener('resize', layout);

  // What the page draws, for tests and for the curious (docs/viewer.md).
  window.unstuckViewer = {
    firstStep: firstStep, lastStep: lastStep, trials: trials.length,
    step: function () { return step; },
    seek: function (n) { pause(); seek(n); render(); return step; },
    play: play, pause: pause,
    playing: function () { return playing; },
    speed: function () { return speed; },
    setSpeed: function (v) { speed = v; speedSel.value = String(v); },
    state: function (k) { return stateAt(trials[k || 0], step); },
    // A seek draws on the next animation frame; these two draw a pending step first, so they
    // always describe the step that step() returns, however late the frame.
    drawn: function (k) { if (dirty) render(); return trials[k || 0].drawn; },
    cursorX: function (k) {
      if (dirty) render();
      return Number(trials[k || 0].timeline.getAttribute('data-cursor-x'));
    },
    stepToX: function (k, s) { return stepToX(trials[k || 0], s); },
    keptSteps: function (k) { return Array.prototype.slice.call(trials[k || 0].steps); },
    patches: function (k) { return patchesAt(trials[k || 0], step); },
    marks: function (k) { return trials[k || 0].meta.marks; }
  };
  layout();
  fromHash();
  render();
  root.setAttribute('data-ready', '1');
  requestAnimationFrame(frame);
})();
)JS";
}

}  // namespace unstuck::render
