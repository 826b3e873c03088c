// The convolution layers of a model as the kernels see them: shape, activation and the kernel
// the chosen kernel set runs. `irtrack layers` prints them; bench_kernels times the layer
// shapes they dump (bench/layer_shapes.csv), so per-kernel numbers are the models' own shapes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "kernels/common/status.h"
#include "kernels/conv/conv2d_reference.h"

namespace irtrack {

// Which convolution kernel runs a layer.
// kDirectOc: the direct kernel vectorised over output channels (conv2d_fast.h, rows_oc).
enum class ConvPath { kReference, kDirect, kPointwise, kDepthwise, kWinogradF2, kWinogradF4, kDirectOc };
const char* conv_path_name(ConvPath p);
// The inverse of conv_path_name; false for an unknown name.
bool parse_conv_path(const std::string& name, ConvPath* p);

struct ConvLayer {
  std::string node;  // the node's name
  Conv2dShape s;
  Activation act = Activation::kNone;
  bool bias = false;
  ConvPath path = ConvPath::kReference;
};

// Every Conv node of a shape-checked graph (Session::graph()), in node order, with the path
// `options` selects for it on the active ISA.
Status conv_layers(const Graph& g, const KernelOptions& options, std::vector<ConvLayer>* out);

// The path `options` selects for one node of a shape-checked graph (kReference for a node
// that is not a valid Conv).
ConvPath conv_node_path(const Graph& g, const Node& n, const KernelOptions& options);

// A depthwise Conv `dw` and the 1x1 Conv `pw` that reads its output (and, with `after`, the
// 1x1 Conv that reads pw's), as one fast kernel (kernels/conv/conv2d_fast.h,
// depthwise_pointwise_rows): bit-identical to the kernels run one after the other, and the
// depthwise output (and pw's, with `after`) is never stored. All must be on their fast paths
// (kDepthwise, kPointwise). Its inputs, in order: dw's x, weights, bias (or none), pw's
// weights, bias (or none), after's weights, bias (or none); its output: pw's, or after's.
Status create_fused_depthwise_pointwise(const Graph& g, const Node& dw, const Node& pw, const Node* after,
                                        const KernelOptions& options, std::unique_ptr<OpKernel>* out);

// Conv `conv` on its fast path with the residual Add after it fused in (residual_fusion.h):
// inputs x, weights, bias (or none), the residual; output the Add's. residual_first: the
// residual is the Add's input 0. An error for a Conv on the reference path.
Status create_conv_residual_add(const Graph& g, const Node& conv, bool residual_first, const KernelOptions& options,
                                std::unique_ptr<OpKernel>* out);

}  // namespace irtrack
