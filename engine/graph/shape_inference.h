// Shape inference and constant folding over the graph IR, with the op registry's rules.
//
// infer_shapes: every node in order gets its outputs' dtypes and shapes from its inputs; a node
// the engine does not run, or an inconsistent shape, is an error naming the node. When a
// tensor already has a shape (graph outputs, tensors of a loaded model file), the inferred one
// must agree — a model file is never trusted.
//
// fold_constants: a node whose inputs are all constants — or a Shape node, whose input shape
// is static — is evaluated with the reference kernels and replaced by constant outputs. This
// folds the Shape/Gather/Unsqueeze/Concat/Cast chains exporters emit (including float64 and
// int64 side computations). Nodes writing a graph output are kept.
//
// eliminate_dead: drops nodes whose outputs nobody reads and tensors no node or graph
// input/output refers to, renumbering the rest.
#pragma once

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

Status infer_shapes(Graph* g);
Status fold_constants(Graph* g, int* folded);
void eliminate_dead(Graph* g, int* removed_nodes);

}  // namespace irtrack
