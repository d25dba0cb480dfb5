cmake_minimum_required(VERSION 3.18)
project(dmesh VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DMESH_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DMESH_WERROR "Treat compiler warnings as errors (CI builds with it)" OFF)
option(DMESH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# CGAL is header-only on Debian 12; GMP/MPFR back its exact number types.
find_package(CGAL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)

# The warnings every dmesh target compiles with (linked PRIVATE, so that they never reach a
# dependency's headers). CI turns them into errors with DMESH_WERROR.
add_library(dmesh_warnings INTERFACE)
target_compile_options(dmesh_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-qual -Wno-unused-parameter
  $<$<BOOL:${DMESH_WERROR}>:-Werror>)

if(DMESH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The exact mesher allocates and frees millions of small lazy-number nodes, and glibc's malloc
# is slow at it (free-list consolidation); with tcmalloc (Debian's libgoogle-perftools-dev) the
# mesher takes a quarter to a third less time (docs/algorithms.md). Executables that link the
# mesher take it (mesher/CMakeLists.txt); without it they work the same, only slower. Not with
# the sanitizers, which bring their own allocator.
option(DMESH_TCMALLOC "Link the executables with tcmalloc when it is installed" ON)
set(DMESH_MALLOC_LIBRARY "")
if(DMESH_TCMALLOC AND NOT DMESH_SANITIZE)
  find_library(DMESH_TCMALLOC_LIBRARY NAMES tcmalloc_minimal)
  if(DMESH_TCMALLOC_LIBRARY)
    set(DMESH_MALLOC_LIBRARY ${DMESH_TCMALLOC_LIBRARY})
    message(STATUS "dmesh: executables use tcmalloc (${DMESH_TCMALLOC_LIBRARY})")
  else()
    message(STATUS "dmesh: tcmalloc not found (libgoogle-perftools-dev): the mesher uses the "
                   "system malloc, about a quarter slower")
  endif()
endif()

# dmesh_room(NAME SOURCES...): a static library for one room. Its public headers live in
# ROOM/include/ROOM/ and are included as "ROOM/header.h"; headers beside the sources are the
# room's own and cannot be included from another room (the folder is not exported).
function(dmesh_room name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PRIVATE dmesh_warnings)
endfunction()

# The rooms, lowest layer first (docs/architecture.md draws the graph; tests/layering checks it).
add_subdirectory(core)
add_subdirectory(mesher)
add_subdirectory(solver)
add_subdirectory(io)
add_subdirectory(check)
add_subdirectory(viewer)
add_subdirectory(pipeline)
add_subdirectory(study)
add_subdirectory(cli)

if(DMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
