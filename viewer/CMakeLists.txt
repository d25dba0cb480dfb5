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
