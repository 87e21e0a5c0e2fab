# Warnings and link settings shared by every earshot target.
function(earshot_target_defaults target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    $<$<BOOL:${EARSHOT_WERROR}>:-Werror>
    # GCC 12 at -O3 reports false -Wrestrict overlaps inside std::string's operator+
    # (GCC bug 105329); the warning says nothing about our code there.
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
  get_target_property(type ${target} TYPE)
  if(EARSHOT_STATIC_RUNTIME AND type STREQUAL "EXECUTABLE")
    # The robot's system is older than the build machine's: carry our own C++ runtime.
    target_link_options(${target} PRIVATE -static-libstdc++ -static-libgcc)
  endif()
endfunction()
option(EARSHOT_WERROR "Treat warnings as errors" OFF)
