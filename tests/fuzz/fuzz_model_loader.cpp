// libFuzzer target over the model loader and the session's validation (shape inference of
// every node, memory plan, kernel creation), then one run when it is cheap. Half the inputs
// are re-sealed (their checksum recomputed) so the fuzzer reaches the graph parser instead of
// stopping at the checksum; half run the fast kernels.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "engine/model/model_file.h"
#include "engine/runtime/session.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::string img(reinterpret_cast<const char*>(data + 1), size - 1);
  if ((data[0] & 1) && img.size() >= 64) {
    const uint64_t c = irtrack::fnv1a64(reinterpret_cast<const uint8_t*>(img.data()) + 64, img.size() - 64);
    std::memcpy(&img[24], &c, 8);
    const uint64_t n = img.size();
    std::memcpy(&img[16], &n, 8);  // file bytes
  }
  irtrack::Session s;
  irtrack::SessionOptions o;
  o.max_arena_bytes = size_t(64) << 20;  // fuzzed shapes may ask for gigabytes
  // Bit 1 of the control byte: the fast kernels (weight packing, Winograd, the depthwise +
  // 1x1 fusion) instead of the reference ones.
  if (data[0] & 2) o.kernels = irtrack::KernelSet::kFast;
  if (!s.load_image(reinterpret_cast<const uint8_t*>(img.data()), img.size(), "fuzz", o).ok()) return 0;
  if (s.flops() < 10000000 && s.arena_bytes() < (size_t(16) << 20)) s.run();
  return 0;
}
