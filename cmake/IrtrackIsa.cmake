# Per-ISA compilation of SIMD kernels.
#
# irtrack_add_isa_variants(<target> <source>) compiles <source> once for every ISA this target
# architecture supports, each copy with only that ISA's flags. The copy sees:
#   IRTRACK_ARCH      the xsimd architecture type (e.g. xsimd::avx2)
#   IRTRACK_ISA_FN(f) f with the ISA suffix appended (f_avx2), for the dispatch table entry
#   IRTRACK_ISA_NAME  the ISA name as a string ("avx2")
# The rest of the library is compiled for the baseline ISA, so nothing but these files may use
# wider instructions, and the dispatch table decides at run time which copy runs.

set(IRTRACK_ISAS "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(IRTRACK_ISAS sse4 avx2 avx512)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(IRTRACK_ISAS neon)
endif()

set(IRTRACK_ISA_FLAGS_sse4 -msse4.2)
set(IRTRACK_ISA_FLAGS_avx2 -mavx2 -mfma)
set(IRTRACK_ISA_FLAGS_avx512 -mavx512f -mavx512bw -mavx512dq -mavx512vl -mavx2 -mfma)
set(IRTRACK_ISA_FLAGS_neon "")
set(IRTRACK_ISA_ARCH_sse4 "xsimd::sse4_2")
set(IRTRACK_ISA_ARCH_avx2 "xsimd::fma3<xsimd::avx2>")
set(IRTRACK_ISA_ARCH_avx512 "xsimd::avx512bw")
set(IRTRACK_ISA_ARCH_neon "xsimd::neon64")

set(IRTRACK_ISA_DEFINITIONS "")
foreach(isa ${IRTRACK_ISAS})
  string(TOUPPER ${isa} ISA_UPPER)
  list(APPEND IRTRACK_ISA_DEFINITIONS IRTRACK_HAVE_ISA_${ISA_UPPER}=1)
endforeach()

function(irtrack_add_isa_variants target source)
  get_filename_component(abs_source ${source} ABSOLUTE)
  get_filename_component(stem ${source} NAME_WE)
  foreach(isa ${IRTRACK_ISAS})
    set(generated ${CMAKE_CURRENT_BINARY_DIR}/isa/${stem}_${isa}.cpp)
    set(content "// Generated: ${stem} compiled for ${isa}.\n"
                "#define IRTRACK_ARCH ${IRTRACK_ISA_ARCH_${isa}}\n"
                "#define IRTRACK_ISA_FN(f) f##_${isa}\n"
                "#define IRTRACK_ISA_NAME \"${isa}\"\n"
                "#include \"${abs_source}\"\n")
    string(CONCAT content ${content})
    if(EXISTS ${generated})
      file(READ ${generated} old)
    else()
      set(old "")
    endif()
    if(NOT old STREQUAL content)
      file(WRITE ${generated} "${content}")
    endif()
    # GCC 12's AVX-512 intrinsic headers trip -Wmaybe-uninitialized and -Wuninitialized on their own
    # _mm512_undefined_* placeholders; the warnings are silenced for these files only.
    set(isa_options ${IRTRACK_ISA_FLAGS_${isa}})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      list(APPEND isa_options -Wno-maybe-uninitialized -Wno-uninitialized)
    endif()
    set_source_files_properties(${generated} PROPERTIES
      COMPILE_OPTIONS "${isa_options}"
      OBJECT_DEPENDS ${abs_source})
    target_sources(${target} PRIVATE ${generated})
  endforeach()
endfunction()
