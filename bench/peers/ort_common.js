// What ort_latency.js and ort_profile.js share: command-line values, the seeded random input
// (the same bytes in both, so their runs are comparable) and the session settings (intra-op
// threads as given, inter-op 1, sequential execution, all graph optimisations).
'use strict';

// The value after `name` on the command line, or `dflt`.
function arg(name, dflt) {
  const i = process.argv.indexOf(name);
  return i > 0 && i + 1 < process.argv.length ? process.argv[i + 1] : dflt;
}

// A Float32Array of the shape's element count from a fixed linear congruential sequence in [0, 1).
function seededInput(shape) {
  const n = shape.reduce((a, b) => a * b, 1);
  const data = new Float32Array(n);
  let s = 1;
  for (let i = 0; i < n; ++i) { s = (s * 1103515245 + 12345) % 2147483648; data[i] = s / 2147483648; }
  return data;
}

// InferenceSession options for `threads` intra-op threads, with `extra` added.
function sessionOptions(threads, extra = {}) {
  return { intraOpNumThreads: threads, interOpNumThreads: 1, executionMode: 'sequential',
    graphOptimizationLevel: 'all', ...extra };
}

module.exports = { arg, seededInput, sessionOptions };
