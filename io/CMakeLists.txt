# File formats: the OBJ/MTL scene reader, the Assimp scene reader (other model formats) and the
# loading of several scene files, the mesh OBJ writer and reader, the solution PLY, the
# baked glTF export, the viewer page around it, and the JSON reports written beside them.
dmesh_room(dmesh_io
  scene_obj.cpp
  scene_assimp.cpp
  scene_load.cpp
  texture_image.cpp
  mesh_obj_writer.cpp
  mesh_obj_reader.cpp
  solution_ply.cpp
  report.cpp
  gltf_writer.cpp
  viewer_page.cpp
)
# nlohmann_json is public: writeMeshObj and writeSolution take the JSON object to merge.
target_link_libraries(dmesh_io PUBLIC dmesh_core dmesh_solver nlohmann_json::nlohmann_json)
# TBB: the OBJ writer formats its lines in parallel.
target_link_libraries(dmesh_io PRIVATE TBB::tbb)
# Debian's libtinygltf (a shared library; tiny_gltf.h is included by gltf_writer.cpp and, for
# its image decoder, texture_image.cpp only).
find_package(TinyGLTF REQUIRED)
target_link_libraries(dmesh_io PRIVATE TinyGLTF::TinyGLTF)
# Debian's libassimp (included by scene_assimp.cpp only).
find_package(assimp REQUIRED)
target_link_libraries(dmesh_io PRIVATE assimp::assimp)
