# earshot::sim — the acoustic simulator and data-set generation (`earshot sim`): room
# impulse responses, scenes, speech sources (files, espeak-ng), resampling. The daemon
# links none of it (tests/daemon/check_daemon_links.sh checks its NEEDED entries).
add_library(earshot_sim
  src/room_acoustics.cpp
  src/fft_convolution.cpp
  src/diffuse_field.cpp
  src/normal_noise.cpp
  src/scene.cpp
  src/voice_activity.cpp
  src/resample.cpp
  src/speech_sources.cpp
  src/voice_change.cpp
  src/dataset_spec.cpp
  src/dataset_generator.cpp)
add_library(earshot::sim ALIAS earshot_sim)
target_include_directories(earshot_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(earshot_sim
  PUBLIC earshot::core earshot::io
  PRIVATE PkgConfig::SAMPLERATE tomlplusplus::tomlplusplus)
earshot_target_defaults(earshot_sim)
