// Graph rewrites the converter applies after import (exact-math rewrites only):
//  * fold_batchnorm: Conv (constant weights, optional constant bias) whose only consumer is a
//    BatchNormalization with constant parameters becomes one Conv with
//    W' = W * s, b' = (b - mean) * s + beta, s = gamma / sqrt(var + eps), per output channel
//    (computed in float64, stored float32);
//  * fuse_silu: Mul(x, Sigmoid(x)) (either operand order), where the Sigmoid's output feeds
//    only that Mul, becomes one node "SiLU" (an irtrack op: x * sigmoid(x));
//  * fuse_conv_activation: a Conv whose only reader is a SiLU or Sigmoid takes it as its
//    "activation" attribute (applied per output after the bias, so the values do not change).
// Removed nodes leave their tensors in place (unused); each pass returns how many it rewrote.
#pragma once

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

Status fold_batchnorm(Graph* g, int* folded);
Status fuse_silu(Graph* g, int* fused);
Status fuse_conv_activation(Graph* g, int* fused);

}  // namespace irtrack
