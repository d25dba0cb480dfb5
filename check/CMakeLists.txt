# The completeness oracle: the light's visibility structure computed independently of the mesher
# (structure), and the check that the mesh resolves it (completeness).
dmesh_room(dmesh_check
  structure.cpp
  completeness.cpp
)
target_link_libraries(dmesh_check PUBLIC dmesh_solver dmesh_mesher nlohmann_json::nlohmann_json
                      PRIVATE TBB::tbb)
