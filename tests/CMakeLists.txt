# GoogleTest suites and Google Benchmark targets. Under a cross toolchain every test
# runs through CMAKE_CROSSCOMPILING_EMULATOR (qemu-user), discovery included.
include(GoogleTest)

set(EARSHOT_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(EARSHOT_SOURCE_DIR "${PROJECT_SOURCE_DIR}")

if(EARSHOT_BUILD_TESTS)
  find_package(GTest REQUIRED)

  add_library(earshot_test_support STATIC support/test_support.cpp support/dds_isolation.cpp)
  target_include_directories(earshot_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(earshot_test_support PUBLIC earshot::core GTest::gmock GTest::gtest)
  target_compile_definitions(earshot_test_support PUBLIC
    EARSHOT_TEST_DATA_DIR="${EARSHOT_TEST_DATA_DIR}"
    EARSHOT_SOURCE_DIR="${EARSHOT_SOURCE_DIR}")
  earshot_target_defaults(earshot_test_support)

  # Emulated runs (qemu) are slower: give discovery and each test room.
  set(discovery_timeout 60)

  # Discovers a suite's tests with `label`; those matching `threads` (a gtest filter, may be
  # empty) get the label `threads` instead: the lock-free and threaded code that the
  # ThreadSanitizer run selects with `ctest -L threads`. (One label each: a list would
  # not survive gtest_discover_tests' PROPERTIES.)
  function(earshot_discover target label threads)
    if(threads STREQUAL "")
      gtest_discover_tests(${target} DISCOVERY_TIMEOUT ${discovery_timeout}
                           PROPERTIES LABELS ${label})
      return()
    endif()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT ${discovery_timeout}
                         TEST_FILTER "${threads}" PROPERTIES LABELS threads)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT ${discovery_timeout}
                         TEST_FILTER "-${threads}" PROPERTIES LABELS ${label})
  endfunction()

  add_executable(earshot_core_tests
    core/array_geometry_test.cpp
    core/framing_test.cpp
    core/mel_filterbank_test.cpp
    core/synthetic_features_test.cpp
    core/feature_robustness_test.cpp
    core/feature_kernels_test.cpp
    core/simd_kernels_test.cpp
    core/doa_coding_test.cpp
    core/evaluation_test.cpp
    core/baselines_test.cpp
    core/frame_pipeline_test.cpp
    core/likelihood_average_test.cpp
    core/signal_gate_test.cpp
    core/channel_health_test.cpp
    core/speaker_tracker_test.cpp
    core/head_pose_test.cpp
    core/track_evaluation_test.cpp
    core/stream_clock_test.cpp)
  target_link_libraries(earshot_core_tests PRIVATE earshot_test_support GTest::gtest_main)
  earshot_target_defaults(earshot_core_tests)
  earshot_discover(earshot_core_tests core "")

  if(EARSHOT_BUILD_IO)
    # tests/core/ files that need the audio reader or a model file (core behaviour on real
    # recordings: the reference features, the SIMD paths) run in this binary.
    add_executable(earshot_io_tests
      io/audio_file_test.cpp
      io/npy_file_test.cpp
      io/geometry_file_test.cpp
      core/reference_features_test.cpp
      io/evaluation_files_test.cpp
      io/outcome_sorter_test.cpp
      io/spsc_ring_test.cpp
      io/replay_source_test.cpp
      io/wake_signal_test.cpp
      io/joint_states_test.cpp
      io/capture_loop_test.cpp
      io/alsa_capture_test.cpp
      io/realtime_test.cpp
      io/model_file_test.cpp
      io/directory_inputs_test.cpp
      io/quantized_models_test.cpp
      core/simd_real_input_test.cpp)
    if(NOT CMAKE_CROSSCOMPILING)
      # The shipped TSNN over three whole clips: minutes under qemu. The emulated builds
      # check the same forward pass on the golden frames (model_file_test.cpp).
      target_sources(earshot_io_tests PRIVATE io/shipped_models_test.cpp)
    endif()
    target_link_libraries(earshot_io_tests PRIVATE earshot_test_support earshot::io
                                                   PkgConfig::SNDFILE GTest::gtest_main)
    earshot_target_defaults(earshot_io_tests)
    earshot_discover(earshot_io_tests io
                     "SpscRing*:WakeSignal*:AudioRing*:CaptureLoop*:AlsaCapture*:ReplaySource.Repeats*")

    # Its own binary: it replaces the global operator new to count allocations (core
    # behaviour, but it loads the shipped models through io).
    add_executable(earshot_allocation_tests core/no_allocation_test.cpp)
    target_link_libraries(earshot_allocation_tests PRIVATE earshot_test_support earshot::io
                                                           GTest::gtest_main)
    earshot_target_defaults(earshot_allocation_tests)
    earshot_discover(earshot_allocation_tests io "")
  endif()

  if(EARSHOT_BUILD_TOOLS)
    add_executable(earshot_sim_tests
      sim/room_acoustics_test.cpp
      sim/scene_test.cpp
      sim/normal_noise_test.cpp
      sim/voice_activity_test.cpp
      sim/voice_change_test.cpp
      sim/dataset_generator_test.cpp)
    target_link_libraries(earshot_sim_tests PRIVATE earshot_test_support earshot::sim
                                                    GTest::gtest_main)
    earshot_target_defaults(earshot_sim_tests)
    # The heaviest statistics of the simulator run on the host only (a minute each under
    # qemu, CI time): EARSHOT_EMULATED says when the binary is built to be emulated.
    target_compile_definitions(earshot_sim_tests PRIVATE
      EARSHOT_EMULATED=$<IF:$<BOOL:${CMAKE_CROSSCOMPILING}>,1,0>)
    earshot_discover(earshot_sim_tests sim "")
  endif()

  # Suites that start a real binary (through the emulator when cross-compiling).
  string(REPLACE ";" " " emulator_command "${CMAKE_CROSSCOMPILING_EMULATOR}")
  # A suite that starts `binary`; its tests matching `threads` (see earshot_discover) are
  # the threaded ones. SERIAL: its tests load the machine (busy processes, a flood of
  # DDS frames) and run alone, label `soak`, so that no other test's timing is theirs.
  function(earshot_add_program_suite target binary threads)
    cmake_parse_arguments(PARSE_ARGV 3 suite "SERIAL" "" "")
    add_executable(${target} tools/cli_runner.cpp ${suite_UNPARSED_ARGUMENTS})
    target_link_libraries(${target} PRIVATE earshot_test_support earshot::io PkgConfig::SNDFILE
                                            GTest::gtest_main)
    target_compile_definitions(${target} PRIVATE
      EARSHOT_CLI="$<TARGET_FILE:${binary}>"
      EARSHOT_EMULATOR="${emulator_command}")
    add_dependencies(${target} ${binary})
    earshot_target_defaults(${target})
    if(suite_SERIAL)
      gtest_discover_tests(${target} DISCOVERY_TIMEOUT ${discovery_timeout}
                           PROPERTIES LABELS soak RUN_SERIAL TRUE)
    else()
      earshot_discover(${target} ${binary} "${threads}")
    endif()
  endfunction()

  if(EARSHOT_BUILD_DAEMON)
    earshot_add_program_suite(earshot_daemon_tests earshotd
      "PublishQueue*:Earshotd.FastReplay*:Earshotd.ASlowWorker*:Earshotd.Notifies*:Earshotd.LiveCapture*:EarshotdDds*:EarshotdFrame*:EarshotdOutputs.AStopSignal*:EarshotdHealth.AStuck*"
      daemon/config_test.cpp
      daemon/publish_queue_test.cpp
      daemon/earshotd_test.cpp
      daemon/earshotd_dds_test.cpp
      daemon/earshotd_frame_test.cpp
      daemon/earshotd_outputs_test.cpp
      daemon/earshotd_health_test.cpp
      daemon/exit_line.cpp
      daemon/live_fifo.cpp
      daemon/notify_socket.cpp
      daemon/source_clip.cpp)
    target_link_libraries(earshot_daemon_tests PRIVATE earshot::daemon)
    target_compile_definitions(earshot_daemon_tests PRIVATE
      EARSHOTD_UNIT="${PROJECT_BINARY_DIR}/systemd/earshotd-build.service")
    # The soak (tests/daemon/soak_test.cpp): an hour of audio, and real time under load.
    earshot_add_program_suite(earshot_soak_tests earshotd "" SERIAL
      daemon/soak_test.cpp
      daemon/exit_line.cpp
      daemon/notify_socket.cpp)
    if(EARSHOT_SANITIZE)
      target_compile_definitions(earshot_soak_tests PRIVATE EARSHOT_SANITIZED)  # skipped there
    endif()
    if(EARSHOT_BUILD_TOOLS)
      # The DDS end-to-end tests and the soak listen with `earshot listen`.
      foreach(suite earshot_daemon_tests earshot_soak_tests)
        target_compile_definitions(${suite} PRIVATE EARSHOT_TOOL="$<TARGET_FILE:earshot>")
        add_dependencies(${suite} earshot)
      endforeach()
    endif()
  endif()

  if(EARSHOT_BUILD_DAEMON AND EARSHOT_BUILD_TOOLS)
    # The daemon links neither the simulator nor libsamplerate (and the CLI, which does,
    # shows that the check can see them). CMAKE_NM is the target's nm in a cross build.
    add_test(NAME DaemonLinks.NoSimulatorInEarshotd
             COMMAND ${CMAKE_COMMAND} -E env NM=${CMAKE_NM}
                     ${CMAKE_CURRENT_SOURCE_DIR}/daemon/check_daemon_links.sh
                     $<TARGET_FILE:earshotd> $<TARGET_FILE:earshot>)
    set_tests_properties(DaemonLinks.NoSimulatorInEarshotd PROPERTIES LABELS earshotd)
  endif()

  if(NOT CMAKE_CROSSCOMPILING AND NOT EARSHOT_SANITIZE)
    # The installed CMake package, used by a project of its own (a cross or instrumented
    # earshot::core cannot link into a plain host program).
    add_test(NAME CMakePackage.AConsumerProjectFindsAndLinksEarshotCore
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/run.sh ${PROJECT_BINARY_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/package_consumer)
    set_tests_properties(CMakePackage.AConsumerProjectFindsAndLinksEarshotCore
                         PROPERTIES LABELS package TIMEOUT 300)
  endif()

  if(EARSHOT_BUILD_TOOLS)
    earshot_add_program_suite(earshot_cli_tests earshot ""
      tools/features_cli_test.cpp
      tools/localize_eval_cli_test.cpp
      tools/listen_cli_test.cpp
      tools/sim_cli_test.cpp
      tools/quantize_cli_test.cpp)
    if(EARSHOT_SANITIZE)
      # ASan holds freed memory in quarantine: the memory tests would measure it, not us.
      target_compile_definitions(earshot_cli_tests PRIVATE EARSHOT_SANITIZED)
    endif()
  endif()
endif()

if(EARSHOT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  foreach(bench features baselines average)
    add_executable(earshot_${bench}_bench bench/${bench}_bench.cpp)
    target_link_libraries(earshot_${bench}_bench PRIVATE earshot::core benchmark::benchmark)
    earshot_target_defaults(earshot_${bench}_bench)
  endforeach()
  # The peak of each instruction mix (x86 only: the cross builds carry no benchmarks).
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$" AND
     "sse41" IN_LIST EARSHOT_KERNEL_ISAS AND "avx2" IN_LIST EARSHOT_KERNEL_ISAS AND
     "avx512" IN_LIST EARSHOT_KERNEL_ISAS)
    add_executable(earshot_peak_bench bench/peak_bench.cpp bench/peak/peak_sse41.cpp
                                      bench/peak/peak_avx2.cpp bench/peak/peak_avx512.cpp)
    # Inline assembly of each instruction set: the assembler needs the extensions enabled.
    set_source_files_properties(bench/peak/peak_sse41.cpp PROPERTIES COMPILE_OPTIONS "-mssse3;-msse4.1")
    set_source_files_properties(bench/peak/peak_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
    set_source_files_properties(bench/peak/peak_avx512.cpp PROPERTIES
                                COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512vnni")
    target_include_directories(earshot_peak_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
    target_link_libraries(earshot_peak_bench PRIVATE earshot::core benchmark::benchmark)
    earshot_target_defaults(earshot_peak_bench)
  endif()
  if(EARSHOT_BUILD_IO)
    add_executable(earshot_networks_bench bench/networks_bench.cpp)  # loads the shipped models
    target_link_libraries(earshot_networks_bench PRIVATE earshot::io benchmark::benchmark)
    target_compile_definitions(earshot_networks_bench PRIVATE
                               EARSHOT_TEST_DATA_DIR="${EARSHOT_TEST_DATA_DIR}")
    earshot_target_defaults(earshot_networks_bench)
  endif()
endif()

# The latency gate (tests/latency/latency_gate.py): instructions per frame of earshotd on
# WAV replay, counted by callgrind, against the committed baseline. The baseline is the
# host Release build's, so the gate runs there only (not emulated, not sanitized).
find_program(VALGRIND valgrind)
if(EARSHOT_BUILD_TESTS AND EARSHOT_BUILD_DAEMON AND EARSHOT_BUILD_TOOLS AND VALGRIND
   AND NOT CMAKE_CROSSCOMPILING AND CMAKE_BUILD_TYPE STREQUAL "Release"
   AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(latency_gate /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/latency/latency_gate.py check
      --earshotd $<TARGET_FILE:earshotd> --earshot $<TARGET_FILE:earshot>)
  add_test(NAME LatencyGate.PassesOnTheCommittedBaseline
           COMMAND ${latency_gate} --report ${PROJECT_BINARY_DIR}/latency-report.md)
  # 5 M extra loop turns per frame (about 20 M instructions, nearly doubling the 21.5 M of a
  # TSNN-GCCFB int8 frame): must be caught.
  add_test(NAME LatencyGate.CatchesAnInjectedSlowdown
           COMMAND ${latency_gate} --clips one_speaker --no-wall-clock --extra-work 5000000
                   --expect-regression)
  set_tests_properties(LatencyGate.PassesOnTheCommittedBaseline LatencyGate.CatchesAnInjectedSlowdown
                       PROPERTIES LABELS latency TIMEOUT 900)
endif()

# Python unit tests (Debian's /usr/bin/python3), host builds only: one test module of
# tests/<folder>, under a label.
function(earshot_python_test name folder module label)
  add_test(NAME ${name} COMMAND /usr/bin/python3 -m unittest -v ${module}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${folder})
  set_tests_properties(${name} PROPERTIES LABELS ${label})
endfunction()
# Python-only tests: nothing of ours is instrumented in them, so the sanitizer builds
# (EARSHOT_SANITIZE, or sanitizer flags) leave them to the host build.
if(EARSHOT_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize"
   AND NOT EARSHOT_SANITIZE)
  # The SSLR importer (standard library) on a fixture the test makes; numpy only to
  # write the fixture's positions as the authors' code does.
  earshot_python_test(SslrImport.ConvertsAFixture train test_sslr_import train)
  earshot_python_test(TrainingData.TargetsAndMetrics train test_training_data train)
  # TSNN's matrix-product form against its convolutions; bf16 against fp32 steps.
  earshot_python_test(TrainingNetworks.FastFormsMatchTheReference train test_networks train)
  earshot_python_test(TrainingSpeed.AllocatorAndBenchmark train test_training_speed train)
  # scripts/eval_output.py, the report scripts' reader of earshot eval's tables.
  earshot_python_test(EvalOutput.ReadsEveryTable train test_eval_output train)
  # scripts/tracking_report.py names what of a tracks row is missing.
  earshot_python_test(TrackingReport.NamesWhatIsMissing train test_tracking_report train)
  # scripts/tune_tracker.py through earshotd on two reference clips, against localize --track.
  earshot_python_test(TuneTracker.ScoresWhatEarshotdPublishes train test_tune_tracker train)
  set_tests_properties(TuneTracker.ScoresWhatEarshotdPublishes PROPERTIES
                       ENVIRONMENT "EARSHOT=$<TARGET_FILE:earshot>;EARSHOTD=$<TARGET_FILE:earshotd>")
  # scripts/report_cache.py's stamps: contents and absolute paths, not the revision.
  earshot_python_test(ReportCache.StampsFollowContents train test_report_cache train)
  # scripts/noise_floor_gate.py's floor and frame levels on hand-computed cases.
  earshot_python_test(NoiseFloorGate.FloorAndLevels train test_noise_floor_gate train)
  # scripts/temporal_average.py's causal average, peak decoding and head turn, by hand.
  earshot_python_test(TemporalAverage.AveragesDecodesAndTurns train test_temporal_average train)
  # The model-file metadata reader the reports take each model's detection threshold from.
  earshot_python_test(ModelMetadata.ThresholdAndDamagedFiles train test_model_metadata train)
  # train.py --init FILE.eshm: a model file (quantized too) rebuilt as the network it holds.
  earshot_python_test(InitFromModelFile.RebuildsTheExportedNetwork train test_init_from_model_file train)
  # The mixed-noise specs stay copies of train.toml and valid.toml but for the noise mix.
  earshot_python_test(MixedNoiseSpecs.DifferOnlyInTheNoiseMix train test_mixed_noise_specs train)
  # One definition of the DDS messages: the IDL, the ROS 2 .msg files and docs/DDS.md agree.
  earshot_python_test(DdsMessages.IdlRosAndDocsAgree dds test_message_definitions dds)
endif()

# The training chain end to end on a tiny simulated set (PyTorch under /usr/bin/python3).
if(EARSHOT_BUILD_TESTS AND EARSHOT_BUILD_TOOLS AND NOT CMAKE_CROSSCOMPILING
   AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize" AND NOT EARSHOT_SANITIZE)
  add_test(NAME TrainSmoke.AllArchitecturesTrainExportAndLocalize
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train/smoke_training.sh $<TARGET_FILE:earshot>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(TrainSmoke.AllArchitecturesTrainExportAndLocalize PROPERTIES
                       LABELS train TIMEOUT 600)
endif()
