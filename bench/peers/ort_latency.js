#!/usr/bin/env node
// ONNX Runtime CPU latency of an ONNX model: warm-up, then N timed runs of session.run on a
// seeded random input; prints one JSON line {model, threads, min_ms, median_ms, runs,
// rss_growth_mb}: rss_growth_mb is the process's peak resident memory at the end minus its
// resident memory just before the session was created (the input already allocated), i.e.
// what loading and running the model added.
//   node bench/peers/ort_latency.js MODEL.onnx --threads 2 --runs 10 --shape 1,3,512,640
// Session settings and input: ort_common.js.
'use strict';
const ort = require('onnxruntime-node');
const { arg, seededInput, sessionOptions } = require('./ort_common');

async function main() {
  const model = process.argv[2];
  if (!model || model.startsWith('--')) {
    console.error('usage: ort_latency.js MODEL.onnx [--threads N] [--runs N] [--shape 1,3,512,640]');
    process.exit(2);
  }
  const threads = parseInt(arg('--threads', '1'), 10);
  const runs = parseInt(arg('--runs', '10'), 10);
  const shape = arg('--shape', '1,3,512,640').split(',').map(Number);
  const data = seededInput(shape);
  const rss_before = process.memoryUsage().rss;
  const session = await ort.InferenceSession.create(model, sessionOptions(threads));
  const feeds = { [session.inputNames[0]]: new ort.Tensor('float32', data, shape) };
  await session.run(feeds);  // warm-up
  const times = [];
  for (let r = 0; r < runs; ++r) {
    const t0 = process.hrtime.bigint();
    await session.run(feeds);
    times.push(Number(process.hrtime.bigint() - t0) / 1e6);
  }
  times.sort((a, b) => a - b);
  const peak_rss = process.resourceUsage().maxRSS * 1024;  // kilobytes
  console.log(JSON.stringify({ model, threads, min_ms: times[0], median_ms: times[Math.floor(runs / 2)], runs,
                               rss_growth_mb: (peak_rss - rss_before) / 1048576 }));
}

main().catch((e) => { console.error('ort_latency: ' + e.message); process.exit(1); });
