// Farneback row kernels: scalar reference table and ISA dispatch.
#include "kernels/flow/farneback_rows.h"

#include "kernels/common/dispatch.h"

namespace irtrack {
namespace {
namespace fs = farneback_scalar;

void sym_vertical(const float* const* rows, const float* k, int r, float* out, int n) {
  fs::sym_vertical(rows, k, r, out, 0, n);
}
void sym_horizontal(const float* e, const float* k, int r, float* out, int n) {
  fs::sym_horizontal(e, k, r, out, 0, n);
}
void poly_vertical(const float* const* rows, const float* g, const float* xg, const float* xxg, int pn,
                   float* t0, float* t1, float* t2, int n) {
  fs::poly_vertical(rows, g, xg, xxg, pn, t0, t1, t2, 0, n);
}
void poly_horizontal(const float* t0, const float* t1, const float* t2, const float* g, const float* xg,
                     const float* xxg, int pn, const double ig[4], float* const out[5], int n) {
  fs::poly_horizontal(t0, t1, t2, g, xg, xxg, pn, ig, out, 0, n);
}
void update_matrices(const FlowMatricesRow& row) { fs::update_matrices(row, row.x_begin, row.x_end); }
void box_vertical(const float* const* rows, int m, float* const out[5], int n) {
  fs::box_vertical(rows, m, out, 0, n);
}
void box_slide(float* const vsum[5], const float* const add[5], const float* const sub[5], int n) {
  fs::box_slide(vsum, add, sub, 0, n);
}
void window_solve(const float* const e[5], const float* k, int m, float scale, float* u, float* v, int n) {
  fs::window_solve(e, k, m, scale, u, v, 0, n);
}

void vsum_init_f64(double* const vsum[5], const float* const* rows, int m, int n) {
  fs::vsum_init_f64(vsum, rows, m, 0, n);
}
void resample_row(const float* src, const int32_t* index, const float* frac, float* out, int n) {
  fs::resample_row(src, index, frac, out, 0, n);
}
void blend_rows(const float* a, const float* b, float f, float s, float* out, int n) {
  fs::blend_rows(a, b, f, s, out, 0, n);
}
void minmax(const float* src, int n, float* lo, float* hi) { fs::minmax(src, 0, n, lo, hi); }
void scale_to_u8(const float* src, uint8_t* dst, int n, float a, float b) { fs::scale_to_u8(src, dst, 0, n, a, b); }

}  // namespace

const FarnebackRowTable& farneback_rows_reference() {
  static const FarnebackRowTable table{&sym_vertical,    &sym_horizontal, &poly_vertical, &poly_horizontal,
                                       &update_matrices, &box_vertical,   &box_slide,
                                       &window_solve,    &vsum_init_f64,
                                       &fs::box_rows_f64, &resample_row,
                                       &blend_rows,      &minmax,
                                       &scale_to_u8};
  return table;
}

IRTRACK_DEFINE_ISA_DISPATCH(FarnebackRowTable, farneback_rows_for, farneback_rows_reference, farneback_rows_table)

}  // namespace irtrack
