# libFuzzer targets (clang only): configure a separate build with
#   CXX=clang++ cmake -S . -B build-fuzz -DIRTRACK_BUILD_FUZZ=ON -DIRTRACK_BUILD_TESTS=ON
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IRTRACK_BUILD_FUZZ needs clang (libFuzzer)")
endif()
foreach(target fuzz_detection_readers fuzz_model_loader)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE irtrack_formats)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
