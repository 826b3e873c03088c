# A cross build (the AArch64 NEON check) compiles GoogleTest from the sources Debian ships
# in libgtest-dev, since the host's GoogleTest libraries are for the host.
if(CMAKE_CROSSCOMPILING AND EXISTS /usr/src/googletest/CMakeLists.txt)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)  # defines GTest::gtest(_main)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# Paths the tests read: committed fixtures, and the shared data set beside the clone.
set(IRTRACK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared data folder")

function(irtrack_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE irtrack_formats GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    IRTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IRTRACK_SHARED_DIR="${IRTRACK_SHARED_DIR}"
    IRTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120)
endfunction()

irtrack_test(test_boxes
  boxes/test_wbf.cpp
  boxes/test_wbf_properties.cpp
  boxes/test_nms_decode.cpp
  boxes/test_score_scan.cpp
  boxes/test_letterbox.cpp)
irtrack_test(test_tracker
  tracker/test_tc_filter.cpp
  tracker/test_gap_fill.cpp)
irtrack_test(test_eval
  eval/test_antiuav_score.cpp
  eval/test_ap50.cpp)
irtrack_test(test_formats
  formats/test_coco_detections.cpp
  formats/test_challenge_format.cpp
  formats/test_frame_key.cpp
  formats/test_npy.cpp)
if(NOT CMAKE_CROSSCOMPILING)
  irtrack_test(test_replay replay/test_replay.cpp)
endif()
irtrack_test(test_model model/test_model_file.cpp model/test_passes.cpp)
irtrack_test(test_engine
  engine/test_reference_kernels.cpp
  engine/test_memory_plan.cpp
  engine/test_session.cpp
  engine/test_conv_fast.cpp
  engine/test_softmax_fast.cpp
  engine/test_maxpool_fast.cpp
  engine/test_resize_fast.cpp
  engine/test_binary_fast.cpp
  engine/test_asff_fusion.cpp
  engine/test_node_graph.cpp
  engine/test_activation_fast.cpp
  engine/test_anchor_concat_fusion.cpp
  engine/test_dfl_fusion.cpp
  engine/test_winograd.cpp
  engine/test_thread_pool.cpp)
irtrack_test(test_framediff
  framediff/test_dynamics_rows.cpp
  framediff/test_frame_dynamics.cpp
  framediff/test_fused_input.cpp)
irtrack_test(test_flow
  flow/test_farneback_rows.cpp
  flow/test_farneback.cpp)
# Its own binary: it replaces the global operator new to count allocations.
irtrack_test(test_flow_allocations flow/test_farneback_allocations.cpp)
if(IRTRACK_WITH_OPENCV)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc video videoio)
  irtrack_test(test_flow_opencv flow/test_farneback_opencv.cpp)
  target_link_libraries(test_flow_opencv PRIVATE ${OpenCV_LIBS})
  target_include_directories(test_flow_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()

if(IRTRACK_WITH_ONNX AND IRTRACK_BUILD_TOOLS)
  irtrack_test(test_converter converter/test_onnx_import.cpp converter/test_golden_models.cpp
               converter/test_onnx_conformance.cpp converter/test_convert_pipeline.cpp)
  target_link_libraries(test_converter PRIVATE irtrack_converter)
  # Its own binary: it replaces the global operator new to count allocations.
  irtrack_test(test_run_allocations converter/test_run_allocates_nothing.cpp)
  target_link_libraries(test_run_allocations PRIVATE irtrack_converter)
endif()

# The PyTorch reference models against ultralytics' published parameter counts, when this
# machine has Debian's python3-torch (CI installs only what the C++ tests need).
execute_process(COMMAND /usr/bin/python3 -c "import torch" RESULT_VARIABLE IRTRACK_NO_TORCH OUTPUT_QUIET ERROR_QUIET)
if(IRTRACK_NO_TORCH EQUAL 0 AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME reference_models COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/models/test_models.py)
endif()

# The CLI end to end: exit codes and messages on good and bad input.
if(IRTRACK_BUILD_TOOLS)
  add_test(NAME cli_errors
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_errors.sh $<TARGET_FILE:irtrack>)
endif()

if(IRTRACK_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
