find_package(Catch2 2 REQUIRED)
include(Catch)

# Labels: fast (unit tests, seconds), slow (whole-pipeline tests), network (needs PyPI). Every
# test target compiles with the project's warnings.

# tests/common/ holds what several test files share ("common/test_support.h").
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

set(DMESH_SCENES_DIR ${PROJECT_SOURCE_DIR}/scenes)
set(DMESH_FIXTURES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)

# Loader tests: no CGAL, fast to build.
add_executable(scene_loader_test mesher/scene_loader_test.cpp)
target_link_libraries(scene_loader_test PRIVATE dmesh_io Catch2::Catch2WithMain)
target_compile_definitions(scene_loader_test PRIVATE
  DMESH_SCENES_DIR="${DMESH_SCENES_DIR}" DMESH_FIXTURES_DIR="${DMESH_FIXTURES_DIR}")
catch_discover_tests(scene_loader_test PROPERTIES LABELS fast)

# The Assimp scene reader and scenes from several files: a glTF copy of the Cornell box written
# by tests/assimp/obj_to_gltf.py, and real models of Debian's assimp-testmodels.
find_path(DMESH_ASSIMP_MODELS_DIR glTF2/BoxTextured-glTF-Binary/BoxTextured.glb
          PATHS /usr/share/assimp/models NO_DEFAULT_PATH)
if(NOT DMESH_ASSIMP_MODELS_DIR)
  message(FATAL_ERROR "assimp-testmodels not found (Debian package assimp-testmodels)")
endif()
add_executable(scene_assimp_test assimp/scene_assimp_test.cpp)
target_link_libraries(scene_assimp_test PRIVATE dmesh_io Catch2::Catch2WithMain)
target_compile_definitions(scene_assimp_test PRIVATE
  DMESH_SCENES_DIR="${DMESH_SCENES_DIR}" DMESH_FIXTURES_DIR="${DMESH_FIXTURES_DIR}"
  DMESH_ASSIMP_MODELS_DIR="${DMESH_ASSIMP_MODELS_DIR}"
  DMESH_OBJ_TO_GLTF="${CMAKE_CURRENT_SOURCE_DIR}/assimp/obj_to_gltf.py")
catch_discover_tests(scene_assimp_test PROPERTIES LABELS fast)

# The uniform-grid baseline; links the exact mesher only to compare the polygon lists.
add_executable(uniform_mesher_test mesher/uniform_mesher_test.cpp)
target_link_libraries(uniform_mesher_test PRIVATE dmesh_study dmesh_io Catch2::Catch2WithMain)
target_compile_definitions(uniform_mesher_test PRIVATE
  DMESH_SCENES_DIR="${DMESH_SCENES_DIR}" DMESH_FIXTURES_DIR="${DMESH_FIXTURES_DIR}")
catch_discover_tests(uniform_mesher_test PROPERTIES LABELS fast)

add_executable(mesher_test
  mesher/chart_line_test.cpp
  mesher/critical_curves_test.cpp
  mesher/eee_curves_test.cpp
  mesher/event_context_test.cpp
  mesher/mesher_test.cpp
  mesher/merge_test.cpp
  mesher/lazy_once_test.cpp
  mesher/rounding_test.cpp
  mesher/receiver_mesh_test.cpp
)
target_link_libraries(mesher_test PRIVATE dmesh_mesher dmesh_io CGAL::CGAL TBB::tbb Catch2::Catch2WithMain)
# White-box: these tests include the mesher's internal headers (mesher/kernel.h, ...), which no
# room can see; only this target opts in.
target_include_directories(mesher_test PRIVATE ${PROJECT_SOURCE_DIR})
# GCC 12 sees CGAL's constrained-face code, inlined here, use an index it cannot prove set.
target_compile_options(mesher_test PRIVATE -Wno-maybe-uninitialized)
target_compile_definitions(mesher_test PRIVATE
  DMESH_SCENES_DIR="${DMESH_SCENES_DIR}" DMESH_FIXTURES_DIR="${DMESH_FIXTURES_DIR}")
catch_discover_tests(mesher_test PROPERTIES LABELS fast)

# Solver tests mesh small scenes in-process, so they link the mesher too.
add_executable(solver_test
  solver/form_factor_test.cpp
  solver/backprojection_test.cpp
  solver/radiosity_test.cpp
  solver/mesh_reader_test.cpp
  solver/solution_io_test.cpp
  solver/reconstruction_test.cpp
  solver/structure_test.cpp
  solver/completeness_test.cpp
)
target_link_libraries(solver_test PRIVATE dmesh_solver dmesh_io dmesh_check dmesh_mesher Catch2::Catch2WithMain)
target_compile_definitions(solver_test PRIVATE
  DMESH_SCENES_DIR="${DMESH_SCENES_DIR}" DMESH_FIXTURES_DIR="${DMESH_FIXTURES_DIR}")
catch_discover_tests(solver_test PROPERTIES LABELS fast)

add_executable(viewer_test
  viewer/image_test.cpp
  viewer/renderer_test.cpp
  viewer/page_test.cpp
  pipeline/adaptive_mesh_test.cpp
)
target_link_libraries(viewer_test PRIVATE dmesh_viewer dmesh_viewer_page dmesh_image_read dmesh_io
                      dmesh_mesher dmesh_pipeline Catch2::Catch2WithMain)
target_compile_definitions(viewer_test PRIVATE
  DMESH_SCENES_DIR="${DMESH_SCENES_DIR}" DMESH_FIXTURES_DIR="${DMESH_FIXTURES_DIR}")
catch_discover_tests(viewer_test PROPERTIES LABELS fast)

# The leak comparison on the leak scenes ([leak]).
add_executable(leak_test leak/leak_test.cpp)
target_link_libraries(leak_test PRIVATE dmesh_study dmesh_io Catch2::Catch2WithMain)
target_compile_definitions(leak_test PRIVATE DMESH_SCENES_DIR="${DMESH_SCENES_DIR}")
catch_discover_tests(leak_test PROPERTIES TIMEOUT 600 LABELS slow)

# Command line: exit codes, messages, no partial output, determinism across runs.
add_test(NAME cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:dmesh> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES TIMEOUT 300 LABELS slow)

# Scene input through Assimp on the command line (see tests/assimp/assimp_cli_test.sh).
add_test(NAME assimp_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/assimp/assimp_cli_test.sh $<TARGET_FILE:dmesh>
                 ${PROJECT_SOURCE_DIR} ${DMESH_ASSIMP_MODELS_DIR})
set_tests_properties(assimp_cli PROPERTIES TIMEOUT 300 LABELS slow)

# The baked glTF export (dmesh run's scene.glb, dmesh export): contents against the solution,
# then the Khronos glTF validator (pinned npm package installed into build/npm by .ci/setup.sh;
# nothing is downloaded at test time) on the files it leaves: 0 errors, 0 warnings.
add_test(NAME gltf_export
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gltf/gltf_test.sh $<TARGET_FILE:dmesh>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/gltf-test)
set_tests_properties(gltf_export PROPERTIES TIMEOUT 300 LABELS slow FIXTURES_SETUP gltf_files)
add_test(NAME gltf_validator
         COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/gltf/validate.js
                 ${CMAKE_BINARY_DIR}/npm/node_modules/gltf-validator
                 ${CMAKE_BINARY_DIR}/gltf-test/run/scene.glb
                 ${CMAKE_BINARY_DIR}/gltf-test/export.glb ${CMAKE_BINARY_DIR}/gltf-test/exposed.glb)
set_tests_properties(gltf_validator PROPERTIES TIMEOUT 120 LABELS fast
                     FIXTURES_REQUIRED gltf_files)

# viewer.html in headless Chromium (Debian's chromium, software WebGL) on the page the
# gltf_export test leaves: console, agreement with `dmesh view`, toggles, camera controls; and
# the page of `dmesh compare` with its two meshes.
find_program(DMESH_CHROMIUM NAMES chromium chromium-browser)
if(NOT DMESH_CHROMIUM)
  set(DMESH_CHROMIUM chromium)  # the test fails, naming it
endif()
add_test(NAME viewer_page
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/page/page_test.sh $<TARGET_FILE:dmesh>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/gltf-test ${CMAKE_BINARY_DIR}/page-test
                 ${DMESH_CHROMIUM})
set_tests_properties(viewer_page PROPERTIES TIMEOUT 180 LABELS slow
                     FIXTURES_REQUIRED gltf_files)

# Cross-check against Mitsuba 3 (pinned, pip-installed into a venv in the build tree;
# fails, never skips, when pip cannot install it). See tests/mitsuba/README.md.
add_test(NAME mitsuba_crosscheck
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mitsuba/run_crosscheck.sh
                 $<TARGET_FILE:dmesh> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(mitsuba_crosscheck PROPERTIES TIMEOUT 900 LABELS "slow;network;mitsuba")

# Property tests on random scenes ([property]): DMESH_PROPERTY_SEEDS="first:count" picks the
# seeds, failing seeds are written to DMESH_PROPERTY_DUMP. See tests/property/README.md.
add_library(dmesh_property STATIC property/random_scene.cpp property/property_checks.cpp)
target_link_libraries(dmesh_property PUBLIC dmesh_viewer dmesh_io dmesh_mesher dmesh_solver)
add_executable(property_test property/property_test.cpp)
target_link_libraries(property_test PRIVATE dmesh_property Catch2::Catch2WithMain)
target_compile_definitions(property_test PRIVATE
  DMESH_PROPERTY_FIXTURES_DIR="${DMESH_FIXTURES_DIR}/property")
catch_discover_tests(property_test PROPERTIES TIMEOUT 600 LABELS slow)
# Shrinks a failing scene to a few faces (not built by default: `make property_minimise`).
add_executable(property_minimise EXCLUDE_FROM_ALL property/property_minimise.cpp)
target_link_libraries(property_minimise PRIVATE dmesh_property)

foreach(t scene_loader_test scene_assimp_test uniform_mesher_test mesher_test solver_test viewer_test leak_test
          dmesh_property property_test property_minimise)
  target_link_libraries(${t} PRIVATE dmesh_warnings)
endforeach()

# Source rules that the build cannot express: the room graph (which room may include which),
# CGAL only in the mesher, and the formatting of the C++ files.
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/rules/check_layering.sh
                               ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS fast)
add_test(NAME clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/rules/check_format.sh
                                   ${PROJECT_SOURCE_DIR})
set_tests_properties(clang_format PROPERTIES LABELS fast)
