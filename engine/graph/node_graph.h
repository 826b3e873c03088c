// One node of a graph as a graph of its own: the node's constant inputs copied in (owned, so
// the new graph outlives the source), its other inputs as graph inputs and its outputs as
// graph outputs, in the node's order, with the source's names, dtypes and shapes. For
// timing one node on its real shapes (bench_engine's node/... benchmarks) and for running one
// layer alone on a full run's intermediates (tests/engine/test_node_graph.cpp).
#pragma once

#include <cstddef>

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

// `g` should have its shapes inferred (a loaded Session's graph()): Session::load_graph
// checks the new graph as it checks any other. An error names a node index out of range, a
// tensor number that does not exist, or a node writing a tensor it reads.
Status node_graph(const Graph& g, size_t node, Graph* out);

}  // namespace irtrack
