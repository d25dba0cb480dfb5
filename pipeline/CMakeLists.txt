# The stages in order: mesh, solve, a posteriori refinement, view (used by run, compare and the
# tests).
dmesh_room(dmesh_pipeline adaptive_mesh.cpp pipeline.cpp)
target_link_libraries(dmesh_pipeline PUBLIC dmesh_mesher dmesh_solver dmesh_viewer
                      PRIVATE TBB::tbb)
