add_executable(irtrack
  irtrack/main.cpp
  irtrack/args.cpp
  irtrack/cmd_fuse.cpp
  irtrack/cmd_score.cpp
)
target_link_libraries(irtrack PRIVATE irtrack_formats)
set_target_properties(irtrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
