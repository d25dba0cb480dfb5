# Radiometry: form factors, backprojection, Embree visibility, gathering, reconstruction, and
# the solver's file formats. No CGAL here: the mesh arrives as plain data.
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)

add_library(dmesh_solver STATIC
  form_factor.cpp
  backprojection.cpp
  embree_scene.cpp
  radiosity.cpp
  reconstruction.cpp
  mesh_reader.cpp
  solution_io.cpp
  leak_metrics.cpp
  structure.cpp
  completeness.cpp
)
target_include_directories(dmesh_solver PUBLIC ${PROJECT_SOURCE_DIR})
# nlohmann_json is public: writeSolution and completenessJson pass JSON objects.
target_link_libraries(dmesh_solver PUBLIC dmesh_scene embree TBB::tbb nlohmann_json::nlohmann_json)
