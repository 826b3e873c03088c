// Internal to engine/ops: each op file registers its ops; shared kernel helpers.
#pragma once

#include <memory>
#include <vector>

#include "engine/ops/op_registry.h"

namespace irtrack {

void register_eltwise_ops(std::vector<OpDef>* ops);
void register_shape_ops(std::vector<OpDef>* ops);
void register_movement_ops(std::vector<OpDef>* ops);
void register_conv_ops(std::vector<OpDef>* ops);
void register_nn_ops(std::vector<OpDef>* ops);

// A kernel that copies input 0 to output 0 (same bytes, new shape).
Status create_copy_kernel(std::unique_ptr<OpKernel>* out);
// fn over [0, items) on the pool, or on the calling thread when `work` (elements) is small.
void parallel_rows(ThreadPool* pool, int64_t items, int64_t work, const RangeFn& fn);
// The same with ThreadPool::parallel_for_balanced (pieces of at least `grain` items move to
// a thread that has finished its own): for kernels whose items do not depend on the thread or
// on how they are grouped into calls.
void parallel_rows_balanced(ThreadPool* pool, int64_t items, int64_t grain, int64_t work, const RangeFn& fn);

}  // namespace irtrack
