// Instruction-set selection: which SIMD variants exist in this build, which the CPU runs,
// and the one process-wide choice every dispatched kernel reads.
#pragma once

#include <string>
#include <vector>

#include "kernels/common/status.h"

namespace irtrack {

// Ordered from least to most capable within one architecture family.
enum class Isa { kScalar = 0, kSse4 = 1, kAvx2 = 2, kAvx512 = 3, kNeon = 4 };

const char* isa_name(Isa isa);
// Accepts scalar|sse4|avx2|avx512|neon (also "reference" as an alias of scalar).
Status parse_isa(const std::string& name, Isa* out);

// True if this binary contains kernels for `isa` AND the running CPU can execute them.
bool isa_available(Isa isa);
// Every available ISA, scalar first. Testers iterate this list.
std::vector<Isa> available_isas();

// The ISA dispatched kernels use: the override if one is set, else the best available one.
// The environment variable IRTRACK_ISA sets the initial override (read once, at first use).
Isa active_isa();
// Forces an ISA for subsequent calls; an error if it is not available here.
Status set_isa_override(Isa isa);
void clear_isa_override();

}  // namespace irtrack
