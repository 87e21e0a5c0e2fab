# The `earshot` command line.
add_executable(earshot
  main.cpp
  features_command.cpp
  localize_command.cpp
  eval_command.cpp
  listen_command.cpp
  sim_command.cpp
  model_command.cpp
  quantize_command.cpp
  recording_frames.cpp
  pr_plot.cpp
  track_plot.cpp
  progress_bar.cpp)
target_include_directories(earshot PRIVATE ${PROJECT_BINARY_DIR}/generated
                                           ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(earshot PRIVATE earshot::core earshot::io earshot::sim CLI11::CLI11
                                      earshot_revision_definition)
earshot_target_defaults(earshot)
install(TARGETS earshot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/packaging/man/earshot.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
