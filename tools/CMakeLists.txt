add_executable(irtrack
  irtrack/main.cpp
  irtrack/args.cpp
  irtrack/cmd_fuse.cpp
  irtrack/cmd_score.cpp
  irtrack/cmd_compare.cpp
  irtrack/cmd_info.cpp
  irtrack/cmd_infer.cpp
  irtrack/cmd_layers.cpp
  irtrack/cmd_detect.cpp
)
target_link_libraries(irtrack PRIVATE irtrack_formats)
# Video decoding for `irtrack dynamics` is the only OpenCV use of the CLI.
if(IRTRACK_WITH_OPENCV)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)
  target_sources(irtrack PRIVATE irtrack/cmd_dynamics.cpp)
  target_compile_definitions(irtrack PRIVATE IRTRACK_TOOLS_HAVE_OPENCV=1)
  target_include_directories(irtrack SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(irtrack PRIVATE ${OpenCV_LIBS})
endif()
# The ONNX converter: libonnx + protobuf, tools side only (never in the core).
if(IRTRACK_WITH_ONNX)
  find_package(Protobuf REQUIRED)
  find_package(ONNX REQUIRED)
  add_library(irtrack_converter STATIC converter/onnx_import.cpp converter/convert_pipeline.cpp)
  target_link_libraries(irtrack_converter PUBLIC irtrack_engine onnx_proto protobuf::libprotobuf)
  target_sources(irtrack PRIVATE irtrack/cmd_convert.cpp)
  target_compile_definitions(irtrack PRIVATE IRTRACK_TOOLS_HAVE_ONNX=1)
  target_link_libraries(irtrack PRIVATE irtrack_converter)
endif()
set_target_properties(irtrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
