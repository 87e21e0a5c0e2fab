# earshotd: the daemon (configuration, threads, replay, systemd notification).
add_library(earshot_daemon STATIC
  src/config.cpp
  src/daemon.cpp
  src/stats.cpp
  src/worker.cpp
  src/health_watch.cpp
  src/head_frame.cpp
  src/jsonl_sink.cpp
  src/audio_input.cpp
  src/publish_queue.cpp)
add_library(earshot::daemon ALIAS earshot_daemon)
target_include_directories(earshot_daemon PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(earshot_daemon PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(earshot_daemon
  PUBLIC earshot::core earshot::io CLI11::CLI11 earshot_revision_definition
  PRIVATE tomlplusplus::tomlplusplus)
earshot_target_defaults(earshot_daemon)

add_executable(earshotd src/main.cpp)
target_link_libraries(earshotd PRIVATE earshot::daemon Threads::Threads)
target_include_directories(earshotd PRIVATE ${PROJECT_BINARY_DIR}/generated)
earshot_target_defaults(earshotd)
install(TARGETS earshotd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})

# The service, its user and its default configuration, where Debian expects them
# (configure with -DCMAKE_INSTALL_PREFIX=/usr).
set(EARSHOTD_PATH ${CMAKE_INSTALL_FULL_SBINDIR}/earshotd)
configure_file(${PROJECT_SOURCE_DIR}/systemd/earshotd.service.in
               ${PROJECT_BINARY_DIR}/systemd/earshotd.service @ONLY)
# The same unit pointing at the build tree's binary, for `systemd-analyze verify` in tests.
set(EARSHOTD_PATH $<TARGET_FILE:earshotd>)
configure_file(${PROJECT_SOURCE_DIR}/systemd/earshotd.service.in
               ${PROJECT_BINARY_DIR}/systemd/earshotd-build.service.in @ONLY)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/systemd/earshotd-build.service
     INPUT ${PROJECT_BINARY_DIR}/systemd/earshotd-build.service.in)
# Debian 12 packages keep units in /lib/systemd/system (the packages set this).
set(EARSHOT_SYSTEMD_UNIT_DIR ${CMAKE_INSTALL_PREFIX}/lib/systemd/system CACHE PATH
    "Where the systemd unit is installed")
install(FILES ${PROJECT_BINARY_DIR}/systemd/earshotd.service
        DESTINATION ${EARSHOT_SYSTEMD_UNIT_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/systemd/earshot.sysusers
        DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/sysusers.d RENAME earshot.conf)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/earshotd.toml
        DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/earshot)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/NOTICE
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/packaging/man/earshotd.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)
# The bundled sample: a replay to try the installed daemon on (README, the package checks).
install(FILES ${PROJECT_SOURCE_DIR}/data/samples/pepper_one_speaker.wav
        DESTINATION ${CMAKE_INSTALL_DATADIR}/earshot/samples)
