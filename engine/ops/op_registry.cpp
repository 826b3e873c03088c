// The op table (see op_registry.h), filled once from the op files.
#include "engine/ops/op_registry.h"

#include "engine/ops/op_defs.h"

namespace irtrack {
namespace {

const std::vector<OpDef>& table() {
  static const std::vector<OpDef> ops = [] {
    std::vector<OpDef> v;
    register_eltwise_ops(&v);
    register_shape_ops(&v);
    register_movement_ops(&v);
    register_conv_ops(&v);
    register_nn_ops(&v);
    return v;
  }();
  return ops;
}

}  // namespace

const OpDef* find_op(const std::string& op) {
  for (const OpDef& d : table())
    if (op == d.op) return &d;
  return nullptr;
}

std::vector<std::string> registered_ops() {
  std::vector<std::string> names;
  for (const OpDef& d : table()) names.push_back(d.op);
  return names;
}

}  // namespace irtrack
