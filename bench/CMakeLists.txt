find_package(benchmark REQUIRED)

set(IRTRACK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared data folder")

add_executable(bench_postprocess bench_postprocess.cpp)
target_link_libraries(bench_postprocess PRIVATE irtrack_formats benchmark::benchmark)
target_compile_definitions(bench_postprocess PRIVATE IRTRACK_SHARED_DIR="${IRTRACK_SHARED_DIR}")
set_target_properties(bench_postprocess PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
