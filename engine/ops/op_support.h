// Helpers shared by the op definitions: attribute access with defaults and errors that name
// the node, constant-input values, shape arithmetic (NumPy broadcasting, axis normalisation).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "kernels/common/status.h"
#include "kernels/tensor/nd_shape.h"

namespace irtrack {

std::string node_label(const Node& n);  // "node 'name' (Op)"
Status node_error(const Node& n, const std::string& what);

int64_t attr_int(const Node& n, const char* name, int64_t dflt);
double attr_float(const Node& n, const char* name, double dflt);
std::string attr_string(const Node& n, const char* name, const std::string& dflt);
std::vector<int64_t> attr_ints(const Node& n, const char* name, const std::vector<int64_t>& dflt);
bool has_attr(const Node& n, const char* name);
// Every attribute of the node must be in `known`: an attribute the kernel would ignore is an
// error, not a silent wrong answer.
Status check_attrs(const Node& n, const std::vector<const char*>& known);

// Input i (or null when omitted or out of range).
const TensorInfo* input_tensor(const Graph& g, const Node& n, size_t i);
// Requires inputs in [min, max] (omitted optional inputs count as present slots).
Status check_arity(const Node& n, size_t min_in, size_t max_in, size_t n_out);
// The values of a constant integer input (int64 or int32), or an error naming the node when
// the input is not a constant.
Status const_ints(const Graph& g, const Node& n, size_t i, std::vector<int64_t>* out);
Status const_floats(const Graph& g, const Node& n, size_t i, std::vector<double>* out);

// axis in [-rank, rank) -> [0, rank); error otherwise.
Status normalize_axis(const Node& n, int64_t axis, int64_t rank, int64_t* out);
Status broadcast_shapes(const Node& n, const std::vector<int64_t>& a, const std::vector<int64_t>& b,
                        std::vector<int64_t>* out);
Status to_nd(const Node& n, const std::vector<int64_t>& shape, NdShape* out);
// Strides of `in` over an output of rank `out_rank` under broadcasting (0 where in's dim is 1).
void broadcast_strides(const NdShape& in, const NdShape& out, int64_t* strides);

int64_t shape_count(const std::vector<int64_t>& s);
// "[1,3,512,640]", for messages.
std::string shape_text(const std::vector<int64_t>& s);

}  // namespace irtrack
