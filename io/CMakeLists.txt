# File formats: the OBJ/MTL scene reader, the mesh OBJ writer and reader, the solution PLY, and
# the JSON reports written beside them.
dmesh_room(dmesh_io
  scene_obj.cpp
  mesh_obj_writer.cpp
  mesh_obj_reader.cpp
  solution_ply.cpp
  report.cpp
)
# nlohmann_json is public: writeMeshObj and writeSolution take the JSON object to merge.
target_link_libraries(dmesh_io PUBLIC dmesh_core dmesh_solver nlohmann_json::nlohmann_json)
