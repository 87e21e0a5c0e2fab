# A downstream project, as a user writes one: earshot found as an installed CMake
# package, earshot::core linked. tests/package_consumer/run.sh builds it against a
# fresh `cmake --install` of the build under test.
cmake_minimum_required(VERSION 3.25)
project(earshot_consumer LANGUAGES CXX)

find_package(earshot 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE earshot::core)
