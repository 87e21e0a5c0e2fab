# libFuzzer targets, one per parser of untrusted input (scripts/fuzz.sh builds and runs
# them; corpus/<target>/ holds the committed seeds). Needs clang: configure with
# -DCMAKE_CXX_COMPILER=clang++ -DEARSHOT_SANITIZE=address,undefined,fuzzer-no-link.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EARSHOT_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

function(earshot_fuzzer name)
  add_executable(${name}_fuzzer ${name}_fuzzer.cpp)
  target_link_libraries(${name}_fuzzer PRIVATE ${ARGN})
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  earshot_target_defaults(${name}_fuzzer)
endfunction()

earshot_fuzzer(model_file earshot::io)
earshot_fuzzer(npy_file earshot::io)
earshot_fuzzer(geometry_file earshot::io)
earshot_fuzzer(evaluation_files earshot::io)
earshot_fuzzer(audio_file earshot::io)
earshot_fuzzer(config earshot::daemon)
earshot_fuzzer(dataset_spec earshot::sim)
