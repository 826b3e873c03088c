// Who makes and who reads each tensor of a graph, for the load-time fusions (conv_fusion,
// asff_fusion, dfl_fusion): a fusion may drop an intermediate only when nothing else reads it.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/graph/graph.h"

namespace irtrack {

struct TensorUses {
  std::vector<int> producer;  // node making each tensor, -1 for inputs and constants
  std::vector<int> reads;     // readers of each tensor; a graph output counts as one more
  explicit TensorUses(const Graph& g) : producer(g.tensors.size(), -1), reads(g.tensors.size(), 0) {
    for (size_t k = 0; k < g.nodes.size(); ++k) {
      for (int32_t id : g.nodes[k].outputs) producer[static_cast<size_t>(id)] = static_cast<int>(k);
      for (int32_t id : g.nodes[k].inputs)
        if (id >= 0) ++reads[static_cast<size_t>(id)];
    }
    for (int32_t id : g.outputs) ++reads[static_cast<size_t>(id)];  // a graph output must be stored
  }
  // The node producing tensor t when t is read exactly once, else -1.
  int single_use_producer(int32_t t) const {
    return t >= 0 && reads[static_cast<size_t>(t)] == 1 ? producer[static_cast<size_t>(t)] : -1;
  }
  // single_use_producer when that node is an `op` node with one output and a first input,
  // else -1 (the links of the chains the fusions match).
  int private_producer(const Graph& g, int32_t t, const char* op) const {
    const int k = single_use_producer(t);
    if (k < 0) return -1;
    const Node& n = g.nodes[static_cast<size_t>(k)];
    return n.op == op && n.outputs.size() == 1 && !n.inputs.empty() && n.inputs[0] >= 0 ? k : -1;
  }
};

}  // namespace irtrack
