#!/usr/bin/env node
// ONNX Runtime's own per-node profile of one run (its profiler, enableProfiling), to set
// beside `irtrack infer MODEL.irm --input X.npy --kernels fast --profile-nodes N`: the same
// session settings and input as ort_latency.js (ort_common.js), RUNS runs, then the last run's kernel time per
// op type and its N slowest nodes (ORT's node names: the ONNX node's output, with ORT's
// layout suffixes such as _nchwc).
//   node bench/peers/ort_profile.js MODEL.onnx [--threads N] [--runs N] [--nodes N] [--shape 1,3,512,640]
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const ort = require('onnxruntime-node');
const { arg, seededInput, sessionOptions } = require('./ort_common');

async function main() {
  const model = process.argv[2];
  if (!model || model.startsWith('--')) {
    console.error('usage: ort_profile.js MODEL.onnx [--threads N] [--runs N] [--nodes N] [--shape 1,3,512,640]');
    process.exit(2);
  }
  const threads = parseInt(arg('--threads', '1'), 10);
  const runs = Math.max(1, parseInt(arg('--runs', '4'), 10));
  const top = parseInt(arg('--nodes', '30'), 10);
  const shape = arg('--shape', '1,3,512,640').split(',').map(Number);
  const data = seededInput(shape);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ort_profile_'));
  try {
    const session = await ort.InferenceSession.create(model,
      sessionOptions(threads, { enableProfiling: true, profileFilePrefix: path.join(dir, 'p') }));
    const feeds = { [session.inputNames[0]]: new ort.Tensor('float32', data, shape) };
    for (let r = 0; r < runs; ++r) await session.run(feeds);
    session.endProfiling();
    const file = fs.readdirSync(dir).find((f) => f.endsWith('.json'));
    if (!file) throw new Error('ONNX Runtime wrote no profile');
    const events = JSON.parse(fs.readFileSync(path.join(dir, file), 'utf8'));
    const run_events = events.filter((e) => e.cat === 'Session' && e.name === 'model_run');
    if (!run_events.length) throw new Error('the profile has no model_run event');
    console.log(`runs (ms): ${run_events.map((e) => (e.dur / 1000).toFixed(1)).join(' ')}; the last one below`);
    const last = run_events[run_events.length - 1];
    const nodes = events.filter((e) => e.cat === 'Node' && e.name.endsWith('_kernel_time') &&
                                       e.ts >= last.ts && e.ts <= last.ts + last.dur);
    const by_op = new Map();
    for (const e of nodes) by_op.set(e.args.op_name, (by_op.get(e.args.op_name) || 0) + e.dur / 1000);
    console.log('by op type (ms):');
    for (const [op, ms] of [...by_op].sort((a, b) => b[1] - a[1])) console.log(`  ${op.padEnd(22)} ${ms.toFixed(3)}`);
    console.log(`slowest ${top} nodes (ms):`);
    nodes.sort((a, b) => b.dur - a.dur);
    for (const e of nodes.slice(0, top)) {
      const out = (e.args.output_type_shape || []).map((t) => JSON.stringify(Object.values(t)[0])).join(' ');
      console.log(`  ${(e.dur / 1000).toFixed(3).padStart(8)}  ${e.args.op_name.padEnd(12)} ${e.name.slice(0, -12)} ${out}`);
    }
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

main().catch((e) => { console.error('ort_profile: ' + e.message); process.exit(1); });
