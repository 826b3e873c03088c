// Challenge label and result files: parsing rules and bad input.
#include <gtest/gtest.h>

#include "engine/formats/challenge_format.h"

namespace irtrack {
namespace {

TEST(Labels, ParsesExistAndRects) {
  std::vector<LabelFrame> l;
  ASSERT_TRUE(parse_labels(R"({"exist": [1, 0, true, 1], "gt_rect": [[1, 2, 3, 4], [], [5, 6, 7, 8], [0, 0, 0, 0]]})",
                           "IR_label.json", &l).ok());
  ASSERT_EQ(l.size(), 4u);
  EXPECT_TRUE(l[0].exist && l[0].has_rect);
  EXPECT_EQ(l[0].rect.w, 3);
  EXPECT_FALSE(l[1].exist);
  EXPECT_TRUE(l[2].exist);
  EXPECT_TRUE(l[3].exist);
  EXPECT_FALSE(l[3].has_rect);  // all-zero rect: skipped by the score
}

void expect_label_error(const std::string& text, const std::string& fragment) {
  std::vector<LabelFrame> l;
  const Status st = parse_labels(text, "IR_label.json", &l);
  ASSERT_FALSE(st.ok()) << text;
  EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
}

TEST(Labels, BadInputIsAClearError) {
  expect_label_error("", "empty file");
  expect_label_error("[1]", "expected an object");
  expect_label_error(R"({"exist": [1]})", "'gt_rect' must be an array");
  expect_label_error(R"({"exist": [1, 1], "gt_rect": [[1,2,3,4]]})", "'exist' has 2 entries but 'gt_rect' has 1");
  expect_label_error(R"({"exist": [2], "gt_rect": [[1,2,3,4]]})", "exist[0]: must be 0, 1");
  expect_label_error(R"({"exist": [1], "gt_rect": [[1,2,3]]})", "gt_rect[0]");
  expect_label_error(R"({"exist": [1], "gt_rect": [[1,2,-3,4]]})", "negative width");
  expect_label_error(R"({"exist": [1], "gt_rect": [[1,2,3,"4"]]})", "expected numbers");
}

TEST(Results, ParsesBoxesEmptiesZeroMarkersAndFrames) {
  TrackResult r;
  ASSERT_TRUE(parse_results(R"({"res": [[1, 2, 3, 4], [], [0]], "frames": ["001", "002", "003"]})",
                            "seq.json", &r).ok());
  ASSERT_EQ(r.res.size(), 3u);
  EXPECT_TRUE(r.res[0].present);
  EXPECT_EQ(r.res[0].box.h, 4);
  EXPECT_FALSE(r.res[1].present);
  EXPECT_FALSE(r.res[2].present);
  EXPECT_EQ(r.frames[2], "003");
  // Round trip through the writer.
  TrackResult back;
  ASSERT_TRUE(parse_results(results_to_json(r), "rt", &back).ok());
  ASSERT_EQ(back.res.size(), 3u);
  EXPECT_EQ(back.res[0].box.x, 1);
  EXPECT_FALSE(back.res[2].present);
  EXPECT_EQ(back.frames, r.frames);
}

void expect_result_error(const std::string& text, const std::string& fragment) {
  TrackResult r;
  const Status st = parse_results(text, "seq.json", &r);
  ASSERT_FALSE(st.ok()) << text;
  EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
}

TEST(Results, BadInputIsAClearError) {
  expect_result_error(R"({"res": 3})", "'res' must be an array");
  expect_result_error(R"({"res": [[1, 2]]})", "res[0]");
  expect_result_error(R"({"res": [[1]]})", "res[0]");
  expect_result_error(R"({"res": [[], [1, 2, 3, -4]]})", "res[1]: negative width");
  expect_result_error(R"({"res": [[1, 2, 3, 4]], "frames": ["a", "b"]})", "as long as 'res'");
  expect_result_error(R"({"res": [[], []], "frames": ["a", "a"]})", "repeats frame 'a'");
  expect_result_error(R"({"res": [[], []], "frames": ["a", 2]})", "frames[1]: must be a string");
}

}  // namespace
}  // namespace irtrack
