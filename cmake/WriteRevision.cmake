# Writes OUTPUT (a source file defining earshot::kRevision, declared in
# tools/revision.hpp) from the git revision of SOURCE_DIR, at build time so that --version
# follows every commit. The file is rewritten only when the revision changes, so an
# unchanged tree rebuilds nothing.
#
#   cmake -DSOURCE_DIR=... -DOUTPUT=... [-DREVISION=...] -P WriteRevision.cmake
#
# REVISION, when given (a build from a source tarball, a distribution's package),
# wins over git; without either the revision is "unknown".
if(NOT REVISION)
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(
      COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} rev-parse --short=12 HEAD
      OUTPUT_VARIABLE REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
      RESULT_VARIABLE git_status ERROR_QUIET)
    if(git_status EQUAL 0)
      # Uncommitted changes to tracked files (after refreshing stale stat data).
      execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} update-index -q --refresh
                      OUTPUT_QUIET ERROR_QUIET)
      execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} diff-index --quiet HEAD --
                      RESULT_VARIABLE dirty ERROR_QUIET)
      if(NOT dirty EQUAL 0)
        string(APPEND REVISION "-dirty")
      endif()
    else()
      set(REVISION "")
    endif()
  endif()
endif()
if(NOT REVISION)
  set(REVISION unknown)
endif()
string(LENGTH "${REVISION}" length)
if(length GREATER 63 OR NOT REVISION MATCHES "^[A-Za-z0-9._+~-]+$")
  message(FATAL_ERROR "revision '${REVISION}': expected at most 63 letters, digits or ._+~-")
endif()
set(content "// Generated at build time by cmake/WriteRevision.cmake; do not edit.\n")
string(APPEND content "#include \"earshot/revision.hpp\"\n\nnamespace earshot {\n")
string(APPEND content "const char kRevision[kRevisionCapacity] = \"${REVISION}\";\n}\n")
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} previous)
endif()
if(NOT "${previous}" STREQUAL "${content}")
  file(WRITE ${OUTPUT} "${content}")
endif()
