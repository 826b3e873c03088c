// libFuzzer target over the readers: COCO detection lists, challenge labels and results,
// and .npy tensors, fed the same bytes. A reader may reject input; it must never
// crash, hang or read out of bounds. The first byte picks the reader so the corpus can
// specialise.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/formats/challenge_format.h"
#include "engine/formats/coco_detections.h"
#include "engine/formats/npy.h"
#include "engine/replay/fuse_replay.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 4) {
    case 0: {
      std::vector<irtrack::CocoDetection> d;
      if (irtrack::parse_coco_detections(text, "fuzz", &d).ok() && !d.empty()) {
        // Whatever parses must replay without failing on its content.
        std::vector<irtrack::ReplaySource> src = {{"fuzz", &d}};
        std::vector<irtrack::SequenceTrack> out;
        irtrack::replay_fusion(src, irtrack::ReplayOptions{}, &out);
      }
      break;
    }
    case 1: {
      std::vector<irtrack::LabelFrame> l;
      irtrack::parse_labels(text, "fuzz", &l);
      break;
    }
    case 3: {
      irtrack::NpyArray a;
      irtrack::parse_npy(text, "fuzz", &a);
      break;
    }
    default: {
      irtrack::TrackResult r;
      irtrack::parse_results(text, "fuzz", &r);
      break;
    }
  }
  return 0;
}
