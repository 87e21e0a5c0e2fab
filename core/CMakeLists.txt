# earshot::core — pure computation: no I/O, no threads, no clocks (DESIGN.md).
add_library(earshot_core
  src/array_geometry.cpp
  src/feature_config.cpp
  src/mel_filterbank.cpp
  src/steering_table.cpp
  src/stft.cpp
  src/feature_kernels_scalar.cpp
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
  src/latency_histogram.cpp
  src/stream_clock.cpp
  src/room_acoustics.cpp
  src/fft_convolution.cpp
  src/scene.cpp
  src/voice_activity.cpp
  src/networks.cpp
  src/network_localizer.cpp)
add_library(earshot::core ALIAS earshot_core)
target_include_directories(earshot_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(earshot_core PUBLIC PkgConfig::FFTW3F Eigen3::Eigen)
target_compile_features(earshot_core PUBLIC cxx_std_20)
earshot_target_defaults(earshot_core)
