# earshot::io — everything that touches files and devices.

# The DDS types, generated from idl/ by idlc at build time. The generated code is C and
# compiled on its own (our C++ warning flags do not apply to it). Final extensibility:
# encoded as XCDR1, which ROS 2's rmw_cyclonedds expects.
idlc_generate(TARGET earshot_msgs_idl FILES ${PROJECT_SOURCE_DIR}/idl/earshot_msgs.idl
              DEFAULT_EXTENSIBILITY final)
add_library(earshot_dds_types STATIC)
target_link_libraries(earshot_dds_types PRIVATE earshot_msgs_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(earshot_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(earshot_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(earshot_io
  src/atomic_file.cpp
  src/standard_streams.cpp
  src/wake_signal.cpp
  src/audio_ring.cpp
  src/replay_source.cpp
  src/pcm_device.cpp
  src/alsa_pcm.cpp
  src/capture_loop.cpp
  src/realtime.cpp
  src/dds.cpp
  src/dds_topics.cpp
  src/dds_discovery.cpp
  src/joint_states.cpp
  src/spatial_noise.cpp
  src/systemd_notify.cpp
  src/audio_file.cpp
  src/audio_windows.cpp
  src/npy_file.cpp
  src/geometry_file.cpp
  src/evaluation_files.cpp
  src/outcome_sorter.cpp
  src/model_file.cpp
  src/localization_methods.cpp)
add_library(earshot::io ALIAS earshot_io)
target_include_directories(earshot_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(earshot_io
  PUBLIC earshot::core earshot_dds_types
  PRIVATE PkgConfig::SNDFILE PkgConfig::SYSTEMD PkgConfig::ALSA tomlplusplus::tomlplusplus)
earshot_target_defaults(earshot_io)

# Where shipped_model_path() looks after $EARSHOT_MODEL_DIR: the installed models, then
# the source tree (a build that was never installed).
set_source_files_properties(src/model_file.cpp PROPERTIES COMPILE_DEFINITIONS
  "EARSHOT_INSTALLED_MODEL_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/earshot/models\";EARSHOT_SOURCE_MODEL_DIR=\"${PROJECT_SOURCE_DIR}/models\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/earshot/models
  FILES_MATCHING PATTERN "*.eshm")
