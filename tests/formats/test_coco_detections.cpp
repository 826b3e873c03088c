// COCO-style detection lists: good input parsed exactly, every kind of bad input an error
// naming the file and the entry.
#include <gtest/gtest.h>

#include "engine/formats/coco_detections.h"

namespace irtrack {
namespace {

Status parse(const std::string& text, std::vector<CocoDetection>* out = nullptr) {
  std::vector<CocoDetection> local;
  return parse_coco_detections(text, "det.json", out ? out : &local);
}

void expect_error(const std::string& text, const std::string& fragment) {
  const Status st = parse(text);
  ASSERT_FALSE(st.ok()) << text;
  EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("det.json"), std::string::npos) << st.message();
}

TEST(CocoDetections, ParsesEntries) {
  std::vector<CocoDetection> d;
  ASSERT_TRUE(parse(R"([{"image_id": "/a/b/seq_1/000123.jpg", "category_id": 0,
                         "bbox": [1.5, 2, 3, 4.25], "score": 0.5},
                        {"image_id": "seq_2/7.png", "bbox": [0, 0, 0, 0], "score": 1}])", &d).ok());
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].sequence, "seq_1");
  EXPECT_EQ(d[0].frame, "000123");
  EXPECT_EQ(d[0].x, 1.5);
  EXPECT_EQ(d[0].h, 4.25);
  EXPECT_EQ(d[0].score, 0.5);
  EXPECT_EQ(d[1].sequence, "seq_2");
  EXPECT_EQ(d[1].category, 0);
  EXPECT_TRUE(parse("[]").ok());
}

TEST(CocoDetections, BadInputIsAClearError) {
  expect_error("", "empty file");
  expect_error("   \n", "empty file");
  expect_error("[{\"image_id\": ", "malformed JSON at byte");
  expect_error("[{\"bbox\": [1, 2, 3, 4], \"score\": NaN}]", "malformed JSON");
  expect_error("{\"a\": 1}", "expected a JSON array");
  expect_error("[3]", "entry 0: expected an object");
  expect_error(R"([{"image_id": 5, "bbox": [1,2,3,4], "score": 0.5}])", "image_id must be a string");
  expect_error(R"([{"image_id": "x.jpg", "bbox": [1,2,3,4], "score": 0.5}])", "not of the form");
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1,2,3], "score": 0.5}])", "4 numbers");
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1,"2",3,4], "score": 0.5}])", "bbox[1] must be a number");
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1,2,-3,4], "score": 0.5}])", "negative width");
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1e999,2,3,4], "score": 0.5}])", "number overflow");
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1,2,3,4]}])", "score is missing");
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1,2,3,4], "score": 1.5}])", "score must be in [0, 1]");
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1,2,3,4], "score": 0.5, "category_id": 0.5}])",
               "category_id must be an integer");
  // The failing entry is named by its index.
  expect_error(R"([{"image_id": "s/f.jpg", "bbox": [1,2,3,4], "score": 0.5},
                   {"image_id": "s/g.jpg", "bbox": [1,2,3,4], "score": -1}])", "entry 1");
}

TEST(CocoDetections, MissingFileIsAnError) {
  std::vector<CocoDetection> d;
  const Status st = read_coco_detections("/nonexistent/det.json", &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("/nonexistent/det.json: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace irtrack
