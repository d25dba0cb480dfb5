cmake_minimum_required(VERSION 3.18)
project(dmesh VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DMESH_BUILD_TESTS "Build the Catch2 test suite" ON)

# CGAL is header-only on Debian 12; GMP/MPFR back its exact number types.
find_package(CGAL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(mesher)
add_subdirectory(solver)
add_subdirectory(viewer)
add_subdirectory(cli)

if(DMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
