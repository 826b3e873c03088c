find_package(benchmark REQUIRED)

set(IRTRACK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared data folder")

add_executable(bench_postprocess bench_postprocess.cpp)
target_link_libraries(bench_postprocess PRIVATE irtrack_formats benchmark::benchmark)
target_compile_definitions(bench_postprocess PRIVATE IRTRACK_SHARED_DIR="${IRTRACK_SHARED_DIR}")
set_target_properties(bench_postprocess PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

if(IRTRACK_WITH_OPENCV)
  find_package(OpenCV REQUIRED COMPONENTS core video videoio)
  add_executable(bench_frame_dynamics bench_frame_dynamics.cpp)
  target_link_libraries(bench_frame_dynamics PRIVATE irtrack_kernels benchmark::benchmark ${OpenCV_LIBS})
  target_include_directories(bench_frame_dynamics SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(bench_frame_dynamics PRIVATE IRTRACK_SHARED_DIR="${IRTRACK_SHARED_DIR}")
  set_target_properties(bench_frame_dynamics PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()

add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE irtrack_engine benchmark::benchmark)
target_compile_definitions(bench_engine PRIVATE IRTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_engine PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_kernels bench_kernels.cpp)
irtrack_add_isa_variants(bench_kernels fma_peak_simd.cpp)
target_link_libraries(bench_kernels PRIVATE irtrack_kernels benchmark::benchmark)
target_compile_definitions(bench_kernels PRIVATE IRTRACK_LAYER_SHAPES_CSV="${PROJECT_SOURCE_DIR}/bench/layer_shapes.csv")
target_include_directories(bench_kernels PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(bench_kernels PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_farneback_rows bench_farneback_rows.cpp)
target_link_libraries(bench_farneback_rows PRIVATE irtrack_kernels benchmark::benchmark)
target_include_directories(bench_farneback_rows PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(bench_farneback_rows PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_memory bench_memory.cpp)
target_link_libraries(bench_memory PRIVATE benchmark::benchmark Threads::Threads)
set_target_properties(bench_memory PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_thread_pool bench_thread_pool.cpp)
target_link_libraries(bench_thread_pool PRIVATE irtrack_kernels benchmark::benchmark)
target_include_directories(bench_thread_pool PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(bench_thread_pool PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
