# Scene model and OBJ/MTL loading: plain C++, no CGAL (cheap to compile, used by every stage).
add_library(dmesh_scene STATIC
  scene_loader.cpp
)
target_include_directories(dmesh_scene PUBLIC ${PROJECT_SOURCE_DIR})

# The exact discontinuity mesher. CGAL stays inside these translation units.
add_library(dmesh_mesher STATIC
  exact_scene.cpp
  critical_curves.cpp
  event_context.cpp
  eee_curves.cpp
  receiver_mesh.cpp
  mesher.cpp
  mesh_export.cpp
  uniform_mesher.cpp
)
target_include_directories(dmesh_mesher PUBLIC ${PROJECT_SOURCE_DIR})
find_package(TBB REQUIRED)
# nlohmann_json is public: writeMeshObj takes the JSON object to merge into its report.
target_link_libraries(dmesh_mesher PUBLIC dmesh_scene nlohmann_json::nlohmann_json
                      PRIVATE CGAL::CGAL TBB::tbb)
