# irtrack_engine: tracker state, evaluation and offline replay (no OpenCV, no protobuf).
add_library(irtrack_engine STATIC
  tracker/tc_filter.cpp
  tracker/track_state.cpp
  tracker/gap_fill.cpp
  eval/antiuav_score.cpp
  eval/ap50.cpp
  graph/graph.cpp
  graph/node_graph.cpp
  graph/passes.cpp
  io/file_io.cpp
  model/model_file.cpp
  graph/shape_inference.cpp
  ops/op_registry.cpp
  ops/op_support.cpp
  ops/ops_eltwise.cpp
  ops/ops_shape.cpp
  ops/ops_movement.cpp
  ops/ops_conv.cpp
  ops/ops_nn.cpp
  runtime/anchor_concat_fusion.cpp
  runtime/asff_fusion.cpp
  runtime/dfl_fusion.cpp
  runtime/conv_fusion.cpp
  runtime/residual_fusion.cpp
  runtime/memory_plan.cpp
  runtime/session.cpp
)
target_link_libraries(irtrack_engine PUBLIC irtrack_kernels)

# irtrack_formats: challenge and detection file formats (JSON through nlohmann-json) and the
# offline replay that reads them; kept out of the core so embedded users need no JSON.
add_library(irtrack_formats STATIC
  formats/json_file.cpp
  formats/frame_key.cpp
  formats/coco_detections.cpp
  formats/challenge_format.cpp
  formats/npy.cpp
  replay/fuse_replay.cpp
  eval/tensor_compare.cpp
)
target_link_libraries(irtrack_formats PUBLIC irtrack_engine nlohmann_json::nlohmann_json)
