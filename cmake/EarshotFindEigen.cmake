# Eigen3::Eigen, for the build and for the installed CMake package alike. Eigen is
# header-only and architecture-independent (/usr/include/eigen3): where its own CMake
# package is out of sight (a cross build's sysroot), the header folder is enough.
find_package(Eigen3 3.3 QUIET NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  find_path(EIGEN3_INCLUDE_DIR Eigen/Dense PATH_SUFFIXES eigen3 REQUIRED)
  add_library(Eigen3::Eigen INTERFACE IMPORTED)
  target_include_directories(Eigen3::Eigen INTERFACE ${EIGEN3_INCLUDE_DIR})
endif()
