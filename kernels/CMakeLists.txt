# irtrack_kernels: numeric kernels, scalar references plus per-ISA SIMD variants.
add_library(irtrack_kernels STATIC
  common/isa.cpp
  boxes/score_scan.cpp
  boxes/nms.cpp
  boxes/decode.cpp
  boxes/letterbox.cpp
  boxes/wbf.cpp
  framediff/dynamics_rows.cpp
  framediff/frame_dynamics.cpp
  framediff/fused_input.cpp
  common/thread_pool.cpp
  common/linear_taps.cpp
  flow/farneback_setup.cpp
  flow/farneback_rows.cpp
  flow/farneback.cpp
  flow/flow_normalize.cpp
  tensor/strided_copy.cpp
  eltwise/binary_reference.cpp
  eltwise/binary_fast.cpp
  eltwise/activation_fast.cpp
  eltwise/weighted_sum.cpp
  eltwise/activation_reference.cpp
  conv/conv2d_reference.cpp
  conv/conv2d_fast.cpp
  conv/winograd_reference.cpp
  pool/maxpool_reference.cpp
  pool/maxpool_fast.cpp
  resize/resize_fast.cpp
  resize/resize_reference.cpp
  softmax/softmax_reference.cpp
  softmax/softmax_fast.cpp
  softmax/dfl_expectation.cpp
  gemm/matmul_reference.cpp
)
irtrack_add_isa_variants(irtrack_kernels boxes/score_scan_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels framediff/dynamics_rows_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels flow/farneback_rows_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels conv/conv2d_fast_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels conv/winograd_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels softmax/softmax_fast_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels softmax/dfl_expectation_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels pool/maxpool_fast_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels resize/resize_fast_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels eltwise/binary_fast_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels eltwise/activation_fast_simd.cpp)
irtrack_add_isa_variants(irtrack_kernels eltwise/weighted_sum_simd.cpp)
target_include_directories(irtrack_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(irtrack_kernels PUBLIC ${IRTRACK_ISA_DEFINITIONS})
find_package(Threads REQUIRED)
target_link_libraries(irtrack_kernels PUBLIC Threads::Threads)
target_include_directories(irtrack_kernels SYSTEM PUBLIC ${XSIMD_INCLUDE_DIR})
