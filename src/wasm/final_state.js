// A trial's final state from the live page's WebAssembly module under Node.js
// (scripts/wasm-check.sh): `node final_state.js MODULE.js CONDITION SEED TRIAL MAX_STEPS` runs
// trial TRIAL of CONDITION (experiment seed SEED, independent starts, the built-in scenario) for
// at most MAX_STEPS through the module's C API (live_api.cpp), in calls of 9,973 steps, and
// prints the state after its last step as `unstuck run --trace` writes its first columns (step,
// x, y, heading, stasis, cyclic, gate, patches_left), the doubles in 17 significant digits.
'use strict';
const [moduleFile, condition, seed, trial, maxSteps] = process.argv.slice(2);
if (maxSteps === undefined) {
  console.error('usage: node final_state.js MODULE.js CONDITION SEED TRIAL MAX_STEPS');
  process.exit(2);
}
require(require('path').resolve(moduleFile))().then((M) => {
  const str = (s) => {
    const n = M.lengthBytesUTF8(s) + 1, p = M._malloc(n);
    M.stringToUTF8(s, p, n);
    return p;
  };
  const fail = () => {
    console.error('final_state: ' + M.UTF8ToString(M._unstuck_live_error()));
    process.exit(2);
  };
  if (!M._unstuck_live_model(str(''), str(''))) fail();
  if (!M._unstuck_live_start(str(condition), str(seed), Number(trial), 0)) fail();
  for (let left = Number(maxSteps); left > 0;) {
    const k = M._unstuck_live_advance(Math.min(left, 9973));
    if (k === 0) break;
    left -= k;
  }
  const p = M._unstuck_live_state() >> 3, h = M.HEAPF64;
  // State fields (live_api.cpp): 0 step, 1 x, 2 y, 3 heading, 4 stasis, 8 patches left,
  // 12 the cycle detector's c (the trace's cyclic column), 6 gate.
  const d = (v) => v.toPrecision(17);
  console.log([h[p], d(h[p + 1]), d(h[p + 2]), d(h[p + 3]), d(h[p + 4]), d(h[p + 12]), d(h[p + 6]),
               h[p + 8]].join(','));
});
