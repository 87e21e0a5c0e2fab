# Shared by the cross toolchain files: find the target's headers, libraries and
# pkg-config files in Debian's multiarch folders (dpkg --add-architecture), never the
# build machine's. Set EARSHOT_CROSS_TRIPLE (e.g. i686-linux-gnu) and
# CMAKE_LIBRARY_ARCHITECTURE (e.g. i386-linux-gnu) before including this file.
set(CMAKE_C_COMPILER ${EARSHOT_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${EARSHOT_CROSS_TRIPLE}-g++)

set(CMAKE_FIND_ROOT_PATH /usr/${EARSHOT_CROSS_TRIPLE} /usr)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/pkgconfig:/usr/share/pkgconfig")
