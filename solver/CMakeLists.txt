# Radiometry: form factors (backprojection, gathering and reconstruction come next).
add_library(dmesh_solver STATIC
  form_factor.cpp
)
target_include_directories(dmesh_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dmesh_solver PUBLIC dmesh_scene)
