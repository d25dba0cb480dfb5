# The leak study: the uniform-grid baseline mesher, leak metrics, and the comparison of the
# discontinuity mesh against uniform meshes of the same budget.
dmesh_room(dmesh_study
  uniform_mesher.cpp
  leak_metrics.cpp
  leak_compare.cpp
  compare_images.cpp
)
target_link_libraries(dmesh_study PUBLIC dmesh_pipeline dmesh_viewer dmesh_mesher dmesh_solver
                      PRIVATE TBB::tbb)
