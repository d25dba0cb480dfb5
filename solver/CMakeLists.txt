# Radiometry: form factors, backprojection, Embree visibility, gathering, reconstruction. No
# CGAL here: the mesh arrives as plain data. Embree stays behind embree_scene.h's pimpl.
find_package(embree 3.13 REQUIRED)
dmesh_room(dmesh_solver
  form_factor.cpp
  backprojection.cpp
  embree_scene.cpp
  radiosity.cpp
  reconstruction.cpp
)
target_link_libraries(dmesh_solver PUBLIC dmesh_core PRIVATE embree TBB::tbb)
