# Rendering only: camera, Embree primary rays, overlays, PNG and EXR files (written
# with zlib: OpenImageIO would load some 250 shared libraries into every dmesh process).
find_package(ZLIB REQUIRED)
# OpenImageIO only reads images back in the tests (dmesh_image_read), with a reader that is not
# dmesh's own.
find_package(OpenImageIO CONFIG REQUIRED)
# Debian's OpenImageIO target lists include directories of optional packages (OpenCV) that may
# not be installed; CMake refuses missing include directories, so keep only those that exist.
foreach(target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${target})
    get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(dirs)
      set(kept "")
      foreach(d IN LISTS dirs)
        if(d MATCHES "^\\$<" OR EXISTS "${d}")
          list(APPEND kept "${d}")
        endif()
      endforeach()
      set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
    endif()
  endif()
endforeach()

dmesh_room(dmesh_viewer
  image.cpp
  camera.cpp
  renderer.cpp
)
target_link_libraries(dmesh_viewer PUBLIC dmesh_solver dmesh_core
                      PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json TBB::tbb)

dmesh_room(dmesh_image_read image_read.cpp)
target_link_libraries(dmesh_image_read PUBLIC dmesh_viewer PRIVATE OpenImageIO::OpenImageIO)

# The interactive viewer page (viewer.html), built from viewer/page/ and the pinned three.js npm
# package that .ci/setup.sh installs into build/npm before configuring, into C++ source: dmesh
# carries the page and reads no file at run time. Without three.js (or Node.js) dmesh still
# builds, and `dmesh run` warns that it writes no page.
set(DMESH_THREE_DIR "${PROJECT_BINARY_DIR}/npm/node_modules/three" CACHE PATH
    "the three.js npm package viewer.html is built with")
find_program(DMESH_NODE node)
if(DMESH_NODE AND EXISTS "${DMESH_THREE_DIR}/package.json")
  file(READ "${DMESH_THREE_DIR}/package.json" three_package)
  string(JSON three_version GET "${three_package}" version)
  message(STATUS "viewer.html: three.js ${three_version} from ${DMESH_THREE_DIR}")
  set(three_files package.json LICENSE build/three.module.js build/three.core.js
      examples/jsm/loaders/GLTFLoader.js examples/jsm/controls/OrbitControls.js
      examples/jsm/utils/BufferGeometryUtils.js examples/jsm/utils/SkeletonUtils.js
      examples/jsm/lines/LineMaterial.js examples/jsm/lines/LineSegments2.js
      examples/jsm/lines/LineSegmentsGeometry.js)
  list(TRANSFORM three_files PREPEND "${DMESH_THREE_DIR}/")
  set(page_dir ${CMAKE_CURRENT_SOURCE_DIR}/page)
  set(page_cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
  add_custom_command(
    OUTPUT ${page_cpp}
    COMMAND ${DMESH_NODE} ${page_dir}/build_page.js ${DMESH_THREE_DIR} ${page_dir} ${page_cpp}
    DEPENDS ${page_dir}/build_page.js ${page_dir}/viewer.html ${page_dir}/viewer.css
            ${page_dir}/viewer.js ${three_files}
    COMMENT "Building viewer.html with three.js ${three_version}"
    VERBATIM)
else()
  message(WARNING "three.js not found in ${DMESH_THREE_DIR} (or no node): dmesh will write no "
                  "viewer.html. bash .ci/setup.sh installs it; then configure again.")
  set(page_cpp page_missing.cpp)
endif()
dmesh_room(dmesh_viewer_page ${page_cpp})
