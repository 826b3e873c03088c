// .npy reader/writer round trips and bad files; the tensor comparison report.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "engine/eval/tensor_compare.h"
#include "engine/formats/json_file.h"
#include "engine/formats/npy.h"

namespace irtrack {
namespace {

std::string tmp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("irtrack_test_") + name)).string();
}

NpyArray floats(const std::vector<float>& v, std::vector<int64_t> shape) {
  NpyArray a;
  a.dtype = NpyDtype::kFloat32;
  a.shape = std::move(shape);
  a.data.resize(v.size() * 4);
  std::memcpy(a.data.data(), v.data(), a.data.size());
  return a;
}

TEST(Npy, RoundTripsShapesAndDtypes) {
  const std::vector<float> v = {1.5f, -2.0f, 3.25f, 0.0f, 5.0f, 6.0f};
  const std::string p = tmp_path("rt.npy");
  ASSERT_TRUE(write_npy(p, NpyDtype::kFloat32, {2, 3}, v.data()).ok());
  NpyArray a;
  ASSERT_TRUE(read_npy(p, &a).ok());
  EXPECT_EQ(a.dtype, NpyDtype::kFloat32);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
  ASSERT_EQ(a.data.size(), 24u);
  EXPECT_EQ(0, std::memcmp(a.data.data(), v.data(), 24));
  const uint8_t u[3] = {1, 2, 255};
  ASSERT_TRUE(write_npy(p, NpyDtype::kUint8, {3}, u).ok());
  ASSERT_TRUE(read_npy(p, &a).ok());
  EXPECT_EQ(a.shape, (std::vector<int64_t>{3}));
  EXPECT_EQ(a.data[2], 255);
  ASSERT_TRUE(write_npy(p, NpyDtype::kFloat32, {}, v.data()).ok());  // a scalar
  ASSERT_TRUE(read_npy(p, &a).ok());
  EXPECT_TRUE(a.shape.empty());
  EXPECT_EQ(a.count(), 1u);
  std::string text;
  ASSERT_TRUE(read_text_file(p, &text).ok());
  EXPECT_EQ(text.size() % 16, 4u);  // 64-aligned header + one float32
  std::filesystem::remove(p);
}

void expect_bad(const std::string& bytes, const std::string& fragment) {
  NpyArray a;
  const Status st = parse_npy(bytes, "x.npy", &a);
  ASSERT_FALSE(st.ok()) << fragment;
  EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
}

std::string with_header(const std::string& dict, size_t payload) {
  std::string h = dict + "\n";
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(h.size() & 0xff);
  out += static_cast<char>(h.size() >> 8);
  return out + h + std::string(payload, '\0');
}

TEST(Npy, BadFilesAreClearErrors) {
  expect_bad("", "bad magic");
  expect_bad("\x93NUMPX\x01\x00\x00\x00", "bad magic");
  expect_bad(std::string("\x93NUMPY\x09\x00\x00\x00", 10), "unsupported .npy version");
  expect_bad(std::string("\x93NUMPY\x01\x00\xff\x00{", 11), "truncated .npy header");
  expect_bad(with_header("{'descr': '<f4', 'shape': (2,), }", 8), "malformed .npy header");
  expect_bad(with_header("{'descr': '>f4', 'fortran_order': False, 'shape': (2,), }", 8), "unsupported dtype");
  expect_bad(with_header("{'descr': '|O', 'fortran_order': False, 'shape': (2,), }", 8), "unsupported dtype");
  expect_bad(with_header("{'descr': '<f4', 'fortran_order': True, 'shape': (2,), }", 8), "Fortran-order");
  expect_bad(with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", 7), "data holds 7 bytes, the shape needs 8");
  expect_bad(with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2, x), }", 8), "malformed shape");
  expect_bad(with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999, 99999999999, 99999999999), }", 8),
             "shape too large");
  NpyArray a;
  EXPECT_FALSE(read_npy("/nonexistent.npy", &a).ok());
}

TEST(TensorCompare, ReportsAbsRelUlpAndIdenticalShare) {
  const float one_up = std::nextafter(1.0f, 2.0f);
  const NpyArray a = floats({1.0f, 2.0f, 0.0f, -0.0f, NAN, 4.0f}, {6});
  const NpyArray b = floats({one_up, 2.5f, 0.0f, 0.0f, NAN, 4.0f}, {6});
  TensorDiff d;
  ASSERT_TRUE(compare_tensors(a, b, &d).ok());
  EXPECT_EQ(d.count, 6u);
  EXPECT_EQ(d.identical, 3u);  // 0 == 0, NaN bits equal, 4 == 4; -0 vs +0 differ in bits
  EXPECT_DOUBLE_EQ(d.max_abs, 0.5);
  EXPECT_EQ(d.worst_index, 1u);
  EXPECT_DOUBLE_EQ(d.max_rel, 0.5 / 2.5);
  EXPECT_EQ(d.max_ulp, static_cast<uint64_t>(1) << 21);  // 2.0 -> 2.5: 0.5 / 2^-22 float steps
  const NpyArray c = floats({1.0f, 2.0f}, {2}), e = floats({1.0f, 2.0f}, {1, 2});
  EXPECT_FALSE(compare_tensors(c, e, &d).ok());
  const NpyArray n1 = floats({1.0f}, {1}), n2 = floats({NAN}, {1});
  ASSERT_TRUE(compare_tensors(n1, n2, &d).ok());
  EXPECT_TRUE(std::isinf(d.max_abs));
}

}  // namespace
}  // namespace irtrack
