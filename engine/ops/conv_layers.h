// The convolution layers of a model as the kernels see them: shape, activation and the kernel
// the chosen kernel set runs. `irtrack layers` prints them; bench_kernels times the layer
// shapes they dump (bench/layer_shapes.csv), so per-kernel numbers are the models' own shapes.
#pragma once

#include <string>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "kernels/common/status.h"
#include "kernels/conv/conv2d_reference.h"

namespace irtrack {

// Which convolution kernel runs a layer.
enum class ConvPath { kReference, kDirect, kPointwise, kDepthwise, kWinogradF2, kWinogradF4 };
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

}  // namespace irtrack
