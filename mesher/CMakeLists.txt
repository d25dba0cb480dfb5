# The exact discontinuity mesher. CGAL stays inside these translation units: the only public
# header is include/mesher/mesher.h (plain types); kernel.h and the CDT types are internal.
dmesh_room(dmesh_mesher
  exact_scene.cpp
  critical_curves.cpp
  event_context.cpp
  eee_curves.cpp
  receiver_mesh.cpp
  mesher.cpp
)
target_link_libraries(dmesh_mesher PUBLIC dmesh_core PRIVATE CGAL::CGAL TBB::tbb)
