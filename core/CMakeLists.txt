# earshot::core — pure computation: no I/O, no threads, no clocks (docs/DESIGN.md).
add_library(earshot_core
  src/array_geometry.cpp
  src/feature_config.cpp
  src/mel_filterbank.cpp
  src/steering_table.cpp
  src/stft.cpp
  src/isa.cpp
  src/kernels/kernel_dispatch.cpp
  src/kernels/feature_kernels_scalar.cpp
  src/kernels/int8_kernels_scalar.cpp
  src/kernels/float_kernels_scalar.cpp
  src/feature_extractor.cpp
  src/framing.cpp
  src/doa_coding.cpp
  src/evaluation.cpp
  src/spatial_covariance.cpp
  src/direction_grid.cpp
  src/srp_localizers.cpp
  src/mvdr_localizer.cpp
  src/music_localizers.cpp
  src/baselines.cpp
  src/frame_pipeline.cpp
  src/likelihood_average.cpp
  src/signal_gate.cpp
  src/channel_health.cpp
  src/speaker_tracker.cpp
  src/head_pose.cpp
  src/track_evaluation.cpp
  src/latency_histogram.cpp
  src/stream_clock.cpp
  src/network_tensors.cpp
  src/networks.cpp
  src/network_localizer.cpp
  src/quantization.cpp
  src/quantized_networks.cpp)
add_library(earshot::core ALIAS earshot_core)
target_include_directories(earshot_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(earshot_core PUBLIC PkgConfig::FFTW3F Eigen3::Eigen)
target_compile_features(earshot_core PUBLIC cxx_std_20)
earshot_target_defaults(earshot_core)
set_target_properties(earshot_core PROPERTIES EXPORT_NAME core)
install(TARGETS earshot_core EXPORT earshotTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development)
if(EARSHOT_SANITIZE MATCHES "undefined")
  # Eigen 3.4's SSE complex packets broadcast a std::complex<float> (4-byte aligned) with
  # an 8-byte _mm_load_sd: undefined behaviour by the letter, harmless on x86, and inside
  # Eigen's own solvers (PartialPivLU, SelfAdjointEigenSolver), where no caller can avoid
  # it. Only those files skip UBSan's alignment check; every other check stays on.
  set_source_files_properties(src/spatial_covariance.cpp src/mvdr_localizer.cpp
                              src/music_localizers.cpp
                              PROPERTIES COMPILE_OPTIONS -fno-sanitize=alignment)
endif()

# SIMD kernels (docs/PERFORMANCE.md): one file per kernel family and instruction set, each
# with its own flags; x86 builds carry all three and choose at run time (core/src/isa.cpp),
# a toolchain may fix the list (Pepper: sse41). -ffp-contract=off for the feature and int8
# files: the int8 paths must round exactly as the scalar reference does.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|i.86)$")
  set(earshot_default_isas sse41 avx2 avx512)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(earshot_default_isas neon)
else()
  set(earshot_default_isas "")
endif()
set(EARSHOT_KERNEL_ISAS "${earshot_default_isas}" CACHE STRING
    "SIMD kernel sets to build (sse41 avx2 avx512 | neon)")
set(earshot_isa_flags_sse41 -mssse3 -msse4.1)
set(earshot_isa_flags_avx2 -mavx2 -mfma)
# GCC 12's own avx512fintrin.h trips -Wmaybe-uninitialized (GCC bug 105593).
set(earshot_isa_flags_avx512 -mavx512f -mavx512bw -mavx512vl -mavx512vnni
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
set(earshot_isa_flags_neon "")
set_source_files_properties(src/kernels/feature_kernels_scalar.cpp
                            src/kernels/int8_kernels_scalar.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
foreach(isa IN LISTS EARSHOT_KERNEL_ISAS)
  if(NOT DEFINED earshot_isa_flags_${isa})
    message(FATAL_ERROR "EARSHOT_KERNEL_ISAS: unknown instruction set '${isa}'")
  endif()
  string(TOUPPER ${isa} ISA)
  set(files src/kernels/feature_kernels_${isa}.cpp src/kernels/int8_kernels_${isa}.cpp)
  target_sources(earshot_core PRIVATE ${files} src/kernels/float_kernels_${isa}.cpp)
  set_source_files_properties(${files} PROPERTIES
                              COMPILE_OPTIONS "${earshot_isa_flags_${isa}};-ffp-contract=off")
  # The float layers may fuse multiply and add: they are compared with a tolerance.
  set_source_files_properties(src/kernels/float_kernels_${isa}.cpp PROPERTIES
                              COMPILE_OPTIONS "${earshot_isa_flags_${isa}}")
  target_compile_definitions(earshot_core PRIVATE EARSHOT_KERNELS_${ISA})
  if(isa STREQUAL "neon")
    # sdot: built for Armv8.2, chosen only when the CPU reports it.
    target_sources(earshot_core PRIVATE src/kernels/int8_kernels_neon_dotprod.cpp)
    set_source_files_properties(src/kernels/int8_kernels_neon_dotprod.cpp PROPERTIES
                                COMPILE_OPTIONS "-march=armv8.2-a+dotprod;-ffp-contract=off")
  endif()
endforeach()
