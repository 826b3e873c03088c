// The dispatch-table pattern shared by every SIMD kernel family.
//
// A family defines a struct of function pointers (its "table"), one scalar table and, in a
// source compiled once per ISA through irtrack_add_isa_variants, one table per ISA named with
// IRTRACK_ISA_FN. IsaTables::select() returns the table for an ISA, falling back to the next
// narrower one a family does not build (kernels/common/isa.h picks the active ISA).
#pragma once

#include "kernels/common/isa.h"

namespace irtrack {

// Per-ISA table pointers of one family; entries an ISA does not build stay null.
template <class Table>
struct IsaTables {
  const Table* scalar = nullptr;
  const Table* sse4 = nullptr;
  const Table* avx2 = nullptr;
  const Table* avx512 = nullptr;
  const Table* neon = nullptr;

  // A family may skip an ISA: fall back to the next narrower one of the same architecture.
  const Table* select(Isa isa) const {
    switch (isa) {
      case Isa::kAvx512:
        if (avx512) return avx512;
        [[fallthrough]];
      case Isa::kAvx2:
        if (avx2) return avx2;
        [[fallthrough]];
      case Isa::kSse4:
        return sse4 ? sse4 : scalar;
      case Isa::kNeon:
        return neon ? neon : scalar;
      case Isa::kScalar:
        break;
    }
    return scalar;
  }
};

}  // namespace irtrack

// Declares `const Table* name_<isa>()` for every ISA compiled into this build and fills an
// IsaTables with them. Use once per family, in its dispatch source.
#ifdef IRTRACK_HAVE_ISA_SSE4
#define IRTRACK_ISA_ENTRY_SSE4(Table, name) const Table* name##_sse4();
#define IRTRACK_ISA_SET_SSE4(t, name) t.sse4 = name##_sse4();
#else
#define IRTRACK_ISA_ENTRY_SSE4(Table, name)
#define IRTRACK_ISA_SET_SSE4(t, name)
#endif
#ifdef IRTRACK_HAVE_ISA_AVX2
#define IRTRACK_ISA_ENTRY_AVX2(Table, name) const Table* name##_avx2();
#define IRTRACK_ISA_SET_AVX2(t, name) t.avx2 = name##_avx2();
#else
#define IRTRACK_ISA_ENTRY_AVX2(Table, name)
#define IRTRACK_ISA_SET_AVX2(t, name)
#endif
#ifdef IRTRACK_HAVE_ISA_AVX512
#define IRTRACK_ISA_ENTRY_AVX512(Table, name) const Table* name##_avx512();
#define IRTRACK_ISA_SET_AVX512(t, name) t.avx512 = name##_avx512();
#else
#define IRTRACK_ISA_ENTRY_AVX512(Table, name)
#define IRTRACK_ISA_SET_AVX512(t, name)
#endif
#ifdef IRTRACK_HAVE_ISA_NEON
#define IRTRACK_ISA_ENTRY_NEON(Table, name) const Table* name##_neon();
#define IRTRACK_ISA_SET_NEON(t, name) t.neon = name##_neon();
#else
#define IRTRACK_ISA_ENTRY_NEON(Table, name)
#define IRTRACK_ISA_SET_NEON(t, name)
#endif

#define IRTRACK_DECLARE_ISA_TABLES(Table, name) \
  IRTRACK_ISA_ENTRY_SSE4(Table, name)           \
  IRTRACK_ISA_ENTRY_AVX2(Table, name)           \
  IRTRACK_ISA_ENTRY_AVX512(Table, name)         \
  IRTRACK_ISA_ENTRY_NEON(Table, name)

#define IRTRACK_FILL_ISA_TABLES(t, name) \
  IRTRACK_ISA_SET_SSE4(t, name)          \
  IRTRACK_ISA_SET_AVX2(t, name)          \
  IRTRACK_ISA_SET_AVX512(t, name)        \
  IRTRACK_ISA_SET_NEON(t, name)

// Defines `const Table& dispatch_fn(Isa)`: the family's table for an ISA (scalar = the
// reference table `reference_fn()`, ISA tables from `name##_<isa>()`), built once.
#define IRTRACK_DEFINE_ISA_DISPATCH(Table, dispatch_fn, reference_fn, name) \
  IRTRACK_DECLARE_ISA_TABLES(Table, name)                                  \
  const Table& dispatch_fn(Isa isa) {                                      \
    static const IsaTables<Table> tables = [] {                            \
      IsaTables<Table> t;                                                  \
      t.scalar = &reference_fn();                                          \
      IRTRACK_FILL_ISA_TABLES(t, name)                                     \
      return t;                                                            \
    }();                                                                   \
    return *tables.select(isa);                                            \
  }

// Defines `const Table* dispatch_fn(Isa)` for a family with no scalar table of its own: the
// ISA's table, the next narrower one, or null (the caller then runs its reference kernel).
#define IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(Table, dispatch_fn, name) \
  IRTRACK_DECLARE_ISA_TABLES(Table, name)                              \
  const Table* dispatch_fn(Isa isa) {                                  \
    static const IsaTables<Table> tables = [] {                        \
      IsaTables<Table> t;                                              \
      IRTRACK_FILL_ISA_TABLES(t, name)                                 \
      return t;                                                        \
    }();                                                               \
    return tables.select(isa);                                         \
  }
