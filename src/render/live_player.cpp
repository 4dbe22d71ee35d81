// The live page's player (live_player.hpp). Plain ES2017 and canvas 2D, no library: it must run
// from a file:// page in Chromium and Firefox with nothing fetched. It drives the WebAssembly
// module's C API (src/wasm/live_api.cpp) and exposes what it does as window.unstuckLive
// (docs/viewer.md), which the browser tests call.
#include "live_player.hpp"

namespace unstuck::render {

const char* live_player_style() {
  return R"CSS(
body { font: 14px/1.4 system-ui, -apple-system, "DejaVu Sans", sans-serif; margin: 16px;
       color: #222; background: #fff; }
h1 { font-size: 20px; margin: 0 0 8px; }
.row { display: flex; flex-wrap: wrap; align-items: center; gap: 10px; margin: 6px 0; }
.row label { white-space: nowrap; }
.row input[type=number], .row input[type=text] { width: 7em; }
.main { display: flex; flex-wrap: wrap; gap: 14px; align-items: flex-start; }
canvas.arena { display: block; border: 1px solid #ccc; background: #fff; cursor: crosshair;
               touch-action: none; }
canvas.timeline { display: block; border: 1px solid #ddd; }
#status { font-variant-numeric: tabular-nums; min-width: 30em; }
#error { color: #b00; white-space: pre-wrap; }
pre { background: #f4f4f4; padding: 6px 8px; overflow-x: auto; white-space: pre-wrap;
      word-break: break-all; margin: 4px 0; }
.note { color: #555; font-size: 12px; }
button { padding: 3px 8px; font-size: 14px; }
)CSS";
}

const char* live_player_script() {
  return R"JS(
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('live-data').textContent);
  var root = document.getElementById('live');
  var M = null;             // the module
  var S = null;             // the model's scenario (unstuck_live_scenario)
  var conditions = [];
  var cfg = { condition: D.condition, seed: D.seed, trial: D.trial, shared: D.shared,
              maxSteps: D.max_steps };
  // The page's own edits, as --set settings after the command line's: constants by key, the
  // barriers' endpoints, and the patches (the whole list, once one is dropped or removed).
  var edits = { constants: {}, barriers: {}, patches: null };
  var restarts = 0, playing = false, speed = 100, lastError = '';
  var trail = [];           // the last steps' [x, y, gate]
  var TRAIL = 3000;
  var tl = { stride: 1, n: 0, step: null, sigma: null, level: null, gate: null, left: null };
  var TL = 4096;            // timeline points kept; the stride doubles when full
  var drag = null;          // {barrier, end: 'a'|'b'|'both', from: [x, y], moved}

  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function cstr(s) {
    var n = M.lengthBytesUTF8(s) + 1, p = M._malloc(n);
    M.stringToUTF8(s, p, n);
    return p;
  }
  function call(fn, strings, rest) {
    var ptrs = strings.map(cstr);
    try { return fn.apply(null, ptrs.concat(rest || [])); }
    finally { ptrs.forEach(function (p) { M._free(p); }); }
  }
  function num(v) { return String(Math.round(v * 10) / 10); }

  // ---- settings and the run ----
  function settings() {
    var out = D.settings.slice();
    Object.keys(edits.constants).forEach(function (k) { out.push(k + '=' + edits.constants[k]); });
    Object.keys(edits.barriers).sort().forEach(function (k) {
      var e = edits.barriers[k];
      out.push('arena.barriers[' + k + '].from=[' + num(e[0]) + ', ' + num(e[1]) + ']');
      out.push('arena.barriers[' + k + '].to=[' + num(e[2]) + ', ' + num(e[3]) + ']');
    });
    if (edits.patches) {
      out.push('arena.patches=[' + edits.patches.map(function (p) {
        return '{x = ' + num(p[0]) + ', y = ' + num(p[1]) + ', size = ' + p[2] +
               (p[4] === 1 ? ', decoy = true' : '') + '}';
      }).join(', ') + ']');
    }
    return out;
  }
  function shellWord(w) {
    return /^[A-Za-z0-9_@%+=:,.\/-]+$/.test(w) ? w : "'" + w.replace(/'/g, "'\\''") + "'";
  }
  function runCommand() {
    var c = 'unstuck run --condition ' + shellWord(cfg.condition) + ' --seed ' + cfg.seed +
            ' --trial ' + cfg.trial + (cfg.shared ? ' --starts shared' : '') + D.scenario_flag;
    settings().forEach(function (s) { c += ' --set ' + shellWord(s); });
    return c + ' --max-steps ' + cfg.maxSteps;
  }
  function clearRun() {
    trail = [];
    tl.stride = 1; tl.n = 0;
    tl.step = new Float64Array(TL); tl.sigma = new Float32Array(TL);
    tl.level = new Float32Array(TL); tl.gate = new Float32Array(TL);
    tl.left = new Float32Array(TL);
  }
  // A new model from the scenario and the settings, then the trial from its start. On bad input
  // the old model and run stay, and the error is shown; returns whether it took.
  function restart() {
    var ok = call(M._unstuck_live_model, [D.scenario_toml, settings().join('\n')]);
    if (!ok) return fail();
    S = JSON.parse(M.UTF8ToString(M._unstuck_live_scenario()));
    ok = call(M._unstuck_live_start, [cfg.condition, String(cfg.seed)],
              [cfg.trial, cfg.shared ? 1 : 0]);
    if (!ok) return fail();
    restarts++;
    lastError = '';
    clearRun();
    record(state(), true);
    showError();
    syncInputs();
    draw();
    return true;
  }
  function fail() {
    lastError = M.UTF8ToString(M._unstuck_live_error());
    showError();
    return false;
  }
  var FIELDS = ['step', 'x', 'y', 'heading', 'stasis', 'level', 'gate', 'taste', 'patches_left',
                'fault_step', 'done', 'r', 'c'];
  function state() {
    var p = M._unstuck_live_state() >> 3, o = {};
    for (var i = 0; i < FIELDS.length; i++) o[FIELDS[i]] = M.HEAPF64[p + i];
    o.done = o.done !== 0;
    return o;
  }
  function patches() {
    var n = M._unstuck_live_patch_count(), p = M._unstuck_live_patches() >> 3, out = [];
    for (var i = 0; i < n; i++) {
      var b = p + 5 * i;
      out.push({ x: M.HEAPF64[b], y: M.HEAPF64[b + 1], size: M.HEAPF64[b + 2],
                 radius: M.HEAPF64[b + 3], eaten: M.HEAPF64[b + 4] !== 0 });
    }
    return out;
  }
  function record(s, force) {
    trail.push([s.x, s.y, s.gate]);
    if (!force && s.step % tl.stride !== 0) return;
    if (tl.n === TL) {  // keep every other point, double the stride
      for (var i = 0; i < TL / 2; i++) {
        ['step', 'sigma', 'level', 'gate', 'left'].forEach(function (k) { tl[k][i] = tl[k][2 * i]; });
      }
      tl.n = TL / 2;
      tl.stride *= 2;
      if (s.step % tl.stride !== 0) return;
    }
    tl.step[tl.n] = s.step; tl.sigma[tl.n] = s.stasis; tl.level[tl.n] = s.level;
    tl.gate[tl.n] = s.gate; tl.left[tl.n] = s.patches_left; tl.n++;
  }
  // Steps on by at most n (to the step limit), recording the steps taken.
  function advance(n) {
    var s = state();
    n = Math.min(n, cfg.maxSteps - s.step);
    if (s.done || n <= 0) return 0;
    var taken = M._unstuck_live_advance(n);
    var count = M._unstuck_live_record_count(), p = M._unstuck_live_record() >> 3;
    for (var i = 0; i < count; i++) {
      var b = p + 9 * i, h = M.HEAPF64;
      record({ step: h[b], x: h[b + 1], y: h[b + 2], stasis: h[b + 4], level: h[b + 5],
               gate: h[b + 6], patches_left: h[b + 8] }, false);
    }
    if (trail.length > TRAIL) trail.splice(0, trail.length - TRAIL);
    return taken;
  }

  // ---- the page ----
  var ui = {};
  function build() {
    var r1 = el('div', { class: 'row' });
    ui.condition = el('select', { id: 'condition' });
    conditions.forEach(function (c) {
      var o = el('option', { value: c.name }, c.name);
      ui.condition.appendChild(o);
    });
    ui.seed = el('input', { id: 'seed', type: 'text', inputmode: 'numeric' });
    ui.trial = el('input', { id: 'trial', type: 'number', min: '0', step: '1' });
    ui.starts = el('select', { id: 'starts' });
    ['independent', 'shared'].forEach(function (v) { ui.starts.appendChild(el('option', { value: v }, v)); });
    [['condition ', ui.condition], ['seed ', ui.seed], ['trial ', ui.trial], ['starts ', ui.starts]]
      .forEach(function (p) { var l = el('label', {}, p[0]); l.appendChild(p[1]); r1.appendChild(l); });
    root.appendChild(r1);

    var r2 = el('div', { class: 'row' });
    ui.constants = {};
    [['tau_sigma', 'τ_σ ', 'detectors.gate.tau_sigma', '0.05'],
     ['w_max', 'w_max ', 'detectors.gate.w_max', '0.5'],
     ['injection', 'injection amplitude ', 'conditions.injection_amplitude', '0.1'],
     ['strategy_time', 'strategy time [s] ', '', '1']].forEach(function (c) {
      var i = el('input', { id: c[0], type: 'number', step: c[3] });
      i.dataset.key = c[2];
      ui.constants[c[0]] = i;
      var l = el('label', {}, c[1]);
      l.appendChild(i);
      r2.appendChild(l);
      i.addEventListener('change', function () {
        var key = i.dataset.key;
        if (!key) return;
        var before = edits.constants[key];
        edits.constants[key] = i.value;
        if (!restart()) {
          if (before === undefined) delete edits.constants[key]; else edits.constants[key] = before;
          syncInputs();
        }
      });
    });
    root.appendChild(r2);

    var r3 = el('div', { class: 'row' });
    ui.play = el('button', { id: 'play', type: 'button' }, 'Play');
    ui.step = el('button', { id: 'step-on', type: 'button' }, 'Step');
    ui.restart = el('button', { id: 'restart', type: 'button' }, 'Restart');
    ui.undo = el('button', { id: 'undo-edits', type: 'button' }, 'Undo edits');
    ui.speed = el('select', { id: 'speed' });
    [1, 10, 100, 1000, 10000].forEach(function (v) {
      ui.speed.appendChild(el('option', { value: String(v) }, v + ' steps/frame'));
    });
    ui.status = el('span', { id: 'status' });
    [ui.play, ui.step, ui.restart, ui.undo, ui.speed, ui.status].forEach(function (e) { r3.appendChild(e); });
    root.appendChild(r3);
    ui.error = el('div', { id: 'error' });
    root.appendChild(ui.error);

    var main = el('div', { class: 'main' });
    ui.arena = el('canvas', { id: 'arena', class: 'arena' });
    ui.timeline = el('canvas', { id: 'timeline', class: 'timeline' });
    main.appendChild(ui.arena);
    main.appendChild(ui.timeline);
    root.appendChild(main);
    root.appendChild(el('p', { class: 'note' },
      'Drag a barrier (its end, or its middle to move it whole); click the arena to drop a ' +
      'patch of size 1; shift-click a patch to remove it. Every change restarts the run. ' +
      'Keys: space plays and pauses, → steps, R restarts.'));
    root.appendChild(el('div', {}, 'The same run in the terminal (its last --trace row is this page\'s state at that step):'));
    ui.command = el('pre', { id: 'command' });
    root.appendChild(ui.command);
    root.appendChild(el('div', { class: 'note' }, 'Page written by: ' + D.command +
      ' (scenario: ' + D.scenario_label + ')'));

    ui.condition.addEventListener('change', function () { cfg.condition = ui.condition.value; restart(); });
    ui.seed.addEventListener('change', function () {
      var before = cfg.seed; cfg.seed = ui.seed.value.trim();
      if (!restart()) { cfg.seed = before; syncInputs(); }
    });
    ui.trial.addEventListener('change', function () {
      var before = cfg.trial, v = Number(ui.trial.value);
      if (!(v >= 0 && v <= 1e9 && Math.floor(v) === v)) { lastError = '--trial: expected a whole number from 0 to 1000000000'; showError(); syncInputs(); return; }
      cfg.trial = v;
      if (!restart()) { cfg.trial = before; syncInputs(); }
    });
    ui.starts.addEventListener('change', function () { cfg.shared = ui.starts.value === 'shared'; restart(); });
    ui.play.addEventListener('click', function () { setPlaying(!playing); });
    ui.step.addEventListener('click', function () { setPlaying(false); advance(1); draw(); });
    ui.restart.addEventListener('click', function () { restart(); });
    ui.undo.addEventListener('click', function () {
      edits = { constants: {}, barriers: {}, patches: null }; restart();
    });
    ui.speed.addEventListener('change', function () { speed = Number(ui.speed.value); });
    document.addEventListener('keydown', function (e) {
      if (e.target && (e.target.tagName === 'INPUT' || e.target.tagName === 'SELECT')) return;
      if (e.key === ' ') { setPlaying(!playing); e.preventDefault(); }
      else if (e.key === 'ArrowRight') { setPlaying(false); advance(1); draw(); e.preventDefault(); }
      else if (e.key === 'r' || e.key === 'R') { restart(); }
    });
    ui.arena.addEventListener('pointerdown', pointerDown);
    ui.arena.addEventListener('pointermove', pointerMove);
    ui.arena.addEventListener('pointerup', pointerUp);
    window.addEventListener('resize', function () { layout(); draw(); });
  }
  function strategyKey() {
    var c = conditions.filter(function (x) { return x.name === cfg.condition; })[0];
    var s = c ? c.strategy : '';
    return (s === 'progress-recovery' || s === 'reward-timeout' || s === 'levy') ? s : '';
  }
  function syncInputs() {
    ui.condition.value = cfg.condition;
    ui.seed.value = cfg.seed;
    ui.trial.value = String(cfg.trial);
    ui.starts.value = cfg.shared ? 'shared' : 'independent';
    ui.speed.value = String(speed);
    if (!S) return;
    ui.constants.tau_sigma.value = S.tau_sigma;
    ui.constants.w_max.value = S.w_max;
    ui.constants.injection.value = S.injection_amplitude;
    var sk = strategyKey(), st = ui.constants.strategy_time;
    st.dataset.key = sk ? 'strategies.' + sk + '.time' : '';
    st.disabled = !sk;
    st.title = sk ? st.dataset.key : 'this condition has no strategy time';
    st.value = sk ? S.strategy_time[sk] : '';
  }
  function showError() { ui.error.textContent = lastError; root.dataset.error = lastError; }
  function setPlaying(p) {
    playing = p;
    ui.play.textContent = p ? 'Pause' : 'Play';
    root.dataset.playing = p ? '1' : '0';
    if (p) requestAnimationFrame(frame);
  }
  function frame() {
    if (!playing) return;
    var taken = advance(speed);
    draw();
    if (taken === 0) { setPlaying(false); return; }
    requestAnimationFrame(frame);
  }

  // ---- drawing ----
  var view = { scale: 1, pad: 8, w: 0, h: 0 };
  function layout() {
    var avail = Math.max(320, Math.min(620, window.innerWidth - 40));
    view.scale = (avail - 2 * view.pad) / Math.max(S.width, S.height);
    view.w = Math.round(S.width * view.scale + 2 * view.pad);
    view.h = Math.round(S.height * view.scale + 2 * view.pad);
    ui.arena.width = view.w; ui.arena.height = view.h;
    ui.timeline.width = Math.max(320, Math.min(620, window.innerWidth - 40));
    ui.timeline.height = 4 * 70 + 20;
  }
  function px(x, y) { return [view.pad + x * view.scale, view.pad + (S.height - y) * view.scale]; }
  function arenaAt(cx, cy) {
    return [(cx - view.pad) / view.scale, S.height - (cy - view.pad) / view.scale];
  }
  function gateColour(g) {
    var f = S.w_max > 0 ? g / S.w_max : 0;
    return f >= D.strong_from ? D.colours.strong : f >= D.weak_from ? D.colours.weak : D.colours.chemotaxis;
  }
  function barriersDrawn() {
    var b = S.barriers.map(function (x) { return x.slice(); });
    if (drag && drag.moved) b[drag.barrier] = drag.now;
    return b;
  }
  function draw() {
    if (!S) return;
    if (ui.arena.width !== view.w || !view.w) layout();
    var g = ui.arena.getContext('2d'), s = state();
    g.clearRect(0, 0, view.w, view.h);
    var o = px(0, S.height);
    g.strokeStyle = D.colours.barrier; g.lineWidth = 2;
    g.strokeRect(o[0], o[1], S.width * view.scale, S.height * view.scale);
    var r0 = px(S.start_region[0], S.start_region[3]);
    g.fillStyle = 'rgba(230,120,160,0.12)';
    g.fillRect(r0[0], r0[1], (S.start_region[2] - S.start_region[0]) * view.scale,
               (S.start_region[3] - S.start_region[1]) * view.scale);
    patches().forEach(function (p, i) {
      // An eaten-up patch: dashed, at its first radius (the scenario's, patches' fourth element).
      var c = px(p.x, p.y), r = p.eaten && S.patches[i] ? S.patches[i][3] : p.radius;
      var decoy = S.patches[i] && S.patches[i][4] === 1;  // scent without food: a ring
      g.beginPath(); g.arc(c[0], c[1], Math.max(1, r * view.scale), 0, 2 * Math.PI);
      if (decoy) { g.strokeStyle = D.colours.patch; g.lineWidth = 3; g.stroke(); }
      else if (p.eaten) { g.setLineDash([3, 3]); g.strokeStyle = D.colours.patch; g.lineWidth = 1; g.stroke(); g.setLineDash([]); }
      else { g.fillStyle = D.colours.patch; g.globalAlpha = 0.55; g.fill(); g.globalAlpha = 1; }
    });
    barriersDrawn().forEach(function (b, i) {
      var a = px(b[0], b[1]), e = px(b[2], b[3]);
      g.strokeStyle = D.colours.barrier; g.lineWidth = 3;
      g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(e[0], e[1]); g.stroke();
      g.fillStyle = drag && drag.barrier === i ? '#d55e00' : '#777';
      [a, e].forEach(function (q) { g.beginPath(); g.arc(q[0], q[1], 4, 0, 2 * Math.PI); g.fill(); });
    });
    g.lineWidth = 2;
    for (var i = 1; i < trail.length; i++) {
      var p0 = px(trail[i - 1][0], trail[i - 1][1]), p1 = px(trail[i][0], trail[i][1]);
      g.strokeStyle = gateColour(trail[i][2]);
      g.globalAlpha = 0.25 + 0.75 * i / trail.length;
      g.beginPath(); g.moveTo(p0[0], p0[1]); g.lineTo(p1[0], p1[1]); g.stroke();
    }
    g.globalAlpha = 1;
    var c = px(s.x, s.y), rr = S.body_radius * view.scale;
    var cond = conditions.filter(function (x) { return x.name === cfg.condition; })[0];
    g.fillStyle = cond ? cond.colour : '#555';
    g.beginPath(); g.arc(c[0], c[1], rr, 0, 2 * Math.PI); g.fill();
    var hx = Math.cos(s.heading), hy = -Math.sin(s.heading);
    g.strokeStyle = '#fff'; g.lineWidth = 1.5;
    g.beginPath(); g.moveTo(c[0], c[1]); g.lineTo(c[0] + hx * rr, c[1] + hy * rr); g.stroke();
    g.strokeStyle = '#000';
    g.beginPath(); g.moveTo(c[0] + hx * rr, c[1] + hy * rr); g.lineTo(c[0] + hx * rr * 1.8, c[1] + hy * rr * 1.8); g.stroke();
    view.body = [c[0], c[1], rr, s.heading];
    drawTimeline(s);
    var t = s.step * S.dt;
    ui.status.textContent = 'step ' + s.step.toLocaleString('en') + ' (t = ' + t.toFixed(1) +
      ' s), patches left ' + s.patches_left + ', σ ' + s.stasis.toFixed(3) + ', ' +
      (cond && cond.recurrence ? 'r ' : 'c ') + s.level.toFixed(3) + ', gate ' + s.gate.toFixed(3) +
      (s.done ? (s.fault_step >= 0 ? ' — numerical fault' : ' — all food found') :
       s.step >= cfg.maxSteps ? ' — step limit' : '') + ', run ' + restarts;
    ui.command.textContent = runCommand();
    root.dataset.step = String(s.step);
    root.dataset.restarts = String(restarts);
  }
  function drawTimeline(s) {
    var g = ui.timeline.getContext('2d'), W = ui.timeline.width, H = 70, left = 44, top = 4;
    g.clearRect(0, 0, W, ui.timeline.height);
    var cond = conditions.filter(function (x) { return x.name === cfg.condition; })[0];
    var last = Math.max(100, s.step);
    var strips = [['σ', tl.sigma, 1, '#0072b2'],
                  [cond && cond.recurrence ? 'r' : 'c', tl.level, 1, '#cc79a7'],
                  ['gate/w_max', tl.gate, S.w_max > 0 ? S.w_max : 1, '#d55e00'],
                  ['patches', tl.left, Math.max(1, S.patches.length), '#009e73']];
    g.font = '11px sans-serif';
    strips.forEach(function (st, k) {
      var y0 = top + k * H, h = H - 14;
      g.strokeStyle = '#ddd'; g.strokeRect(left, y0, W - left - 4, h);
      g.fillStyle = '#333'; g.fillText(st[0], 2, y0 + 12);
      g.strokeStyle = st[3]; g.lineWidth = 1.2; g.beginPath();
      for (var i = 0; i < tl.n; i++) {
        var x = left + (W - left - 4) * tl.step[i] / last;
        var y = y0 + h - h * Math.max(0, Math.min(1, st[1][i] / st[2]));
        if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
      }
      g.stroke();
    });
    g.fillStyle = '#333';
    g.fillText('0', left, top + 4 * H + 4);
    var lt = last.toLocaleString('en') + ' steps';
    g.fillText(lt, W - 4 - g.measureText(lt).width, top + 4 * H + 4);
  }

  // ---- editing the arena ----
  function canvasPoint(e) {
    var r = ui.arena.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }
  function distToSegment(p, a, b) {
    var dx = b[0] - a[0], dy = b[1] - a[1], l = dx * dx + dy * dy;
    var t = l > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l)) : 0;
    return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
  }
  function pointerDown(e) {
    if (!S) return;
    var q = canvasPoint(e), best = null;
    S.barriers.forEach(function (b, i) {
      var a = px(b[0], b[1]), z = px(b[2], b[3]);
      var da = Math.hypot(q[0] - a[0], q[1] - a[1]), dz = Math.hypot(q[0] - z[0], q[1] - z[1]);
      var ds = distToSegment(q, a, z);
      var cand = da <= 8 ? [da, 'a'] : dz <= 8 ? [dz, 'b'] : ds <= 6 ? [ds + 8, 'both'] : null;
      if (cand && (!best || cand[0] < best.d)) best = { d: cand[0], barrier: i, end: cand[1] };
    });
    drag = best ? { barrier: best.barrier, end: best.end, from: arenaAt(q[0], q[1]), moved: false,
                    now: S.barriers[best.barrier].slice() }
                : { barrier: -1, from: arenaAt(q[0], q[1]), start: q, moved: false, shift: e.shiftKey };
    ui.arena.setPointerCapture && ui.arena.setPointerCapture(e.pointerId);
  }
  function pointerMove(e) {
    if (!drag || drag.barrier < 0) return;
    var q = canvasPoint(e), p = arenaAt(q[0], q[1]), b = S.barriers[drag.barrier].slice();
    var dx = p[0] - drag.from[0], dy = p[1] - drag.from[1];
    if (drag.end === 'a' || drag.end === 'both') { b[0] += dx; b[1] += dy; }
    if (drag.end === 'b' || drag.end === 'both') { b[2] += dx; b[3] += dy; }
    drag.now = b.map(function (v) { return Math.round(v * 10) / 10; });
    drag.moved = true;
    draw();
  }
  function pointerUp(e) {
    if (!drag) return;
    var d = drag;
    drag = null;
    if (d.barrier >= 0) {
      if (d.moved) moveBarrier(d.barrier, d.now); else draw();
      return;
    }
    var p = d.from;
    if (d.shift) removePatchAt(p); else dropPatch(p[0], p[1], 1);
  }
  function moveBarrier(i, b) {
    var before = edits.barriers[i];
    edits.barriers[i] = b;
    if (!restart()) {
      if (before === undefined) delete edits.barriers[i]; else edits.barriers[i] = before;
      draw();
      return false;
    }
    return true;
  }
  function dropPatch(x, y, size) {
    var before = edits.patches;
    edits.patches = S.patches.map(function (p) { return p.slice(); });
    edits.patches.push([Math.round(x * 10) / 10, Math.round(y * 10) / 10, size]);
    if (!restart()) { edits.patches = before; draw(); return false; }
    return true;
  }
  function removePatchAt(p) {
    var k = -1, best = Infinity;
    S.patches.forEach(function (q, i) {
      var d = Math.hypot(q[0] - p[0], q[1] - p[1]);
      if (d < best && d <= q[3] + 2) { best = d; k = i; }
    });
    if (k < 0) return false;
    var before = edits.patches;
    edits.patches = S.patches.filter(function (q, i) { return i !== k; });
    if (!restart()) { edits.patches = before; draw(); return false; }
    return true;
  }

  // ---- for scripts and tests ----
  function digits(v) { return Number.isFinite(v) ? v.toPrecision(17) : String(v); }
  window.unstuckLive = {
    ready: false,
    state: function () { return state(); },
    // The state as `unstuck run --trace` writes its columns step,x,y,heading,stasis,cyclic,gate,
    // patches_left, the doubles in 17 significant digits.
    stateText: function () {
      var s = state();
      return [s.step, digits(s.x), digits(s.y), digits(s.heading), digits(s.stasis), digits(s.c),
              digits(s.gate), s.patches_left].join(',');
    },
    patches: function () { return patches(); },
    scenario: function () { return S; },
    conditions: function () { return conditions; },
    settings: function () { return settings(); },
    command: function () { return runCommand(); },
    error: function () { return lastError; },
    restarts: function () { return restarts; },
    trailLength: function () { return trail.length; },
    timelinePoints: function () { return tl.n; },
    // Set any of condition, seed, trial, shared, maxSteps and restart; false (and the error) on
    // bad input.
    configure: function (o) {
      var before = Object.assign({}, cfg);
      Object.keys(o || {}).forEach(function (k) { cfg[k] = k === 'seed' ? String(o[k]) : o[k]; });
      if (!restart()) { cfg = before; syncInputs(); return false; }
      return true;
    },
    setConstant: function (key, value) {
      var before = edits.constants[key];
      edits.constants[key] = String(value);
      if (!restart()) {
        if (before === undefined) delete edits.constants[key]; else edits.constants[key] = before;
        return false;
      }
      return true;
    },
    moveBarrier: function (i, b) { return moveBarrier(i, b); },
    dropPatch: function (x, y, size) { return dropPatch(x, y, size || 1); },
    // Steps on by n now (in calls of at most `chunk` steps), returning the state.
    run: function (n, chunk) {
      chunk = chunk || 10000;
      while (n > 0) {
        var k = advance(Math.min(n, chunk));
        if (k === 0) break;
        n -= k;
      }
      draw();
      return state();
    },
    play: function () { setPlaying(true); },
    pause: function () { setPlaying(false); },
    playing: function () { return playing; },
    setSpeed: function (v) { speed = v; syncInputs(); },
    // Where the page draws things, in canvas pixels (for clicking and dragging); body():
    // centre x, y, radius and the heading drawn.
    toCanvas: function (x, y) { return px(x, y); },
    body: function () { return view.body; }
  };

  // A link may name the trial and run it: #condition=NAME&seed=S&trial=K&starts=shared&steps=N
  // (each optional). After running N steps the page puts the state's text (stateText()) in
  // #live's data-state and, where the browser has window.dump (Firefox, with the preference
  // browser.dom.window.dump.enabled), writes it to standard output: how Firefox is checked.
  function fromHash() {
    var h = {}, steps = 0;
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var i = kv.indexOf('=');
      if (i > 0) h[decodeURIComponent(kv.slice(0, i))] = decodeURIComponent(kv.slice(i + 1));
    });
    if (h.condition) cfg.condition = h.condition;
    if (h.seed) cfg.seed = h.seed;
    if (h.trial && /^[0-9]+$/.test(h.trial)) cfg.trial = Number(h.trial);
    if (h.starts) cfg.shared = h.starts === 'shared';
    if (h.steps && /^[0-9]+$/.test(h.steps)) {
      steps = Number(h.steps);
      cfg.maxSteps = Math.max(cfg.maxSteps, steps);
    }
    return steps;
  }

  createUnstuckLive().then(function (module) {
    M = module;
    conditions = JSON.parse(M.UTF8ToString(M._unstuck_live_conditions()));
    build();
    var steps = fromHash();
    if (!restart()) {
      root.dataset.ready = 'error';
      return;
    }
    layout();
    if (steps > 0) {
      window.unstuckLive.run(steps);
      var text = window.unstuckLive.stateText();
      root.dataset.state = text;
      if (typeof window.dump === 'function') window.dump('unstuck-live-state: ' + text + '\n');
    }
    draw();
    window.unstuckLive.ready = true;
    root.dataset.ready = '1';
  });
})();
)JS";
}

}  // namespace unstuck::render
