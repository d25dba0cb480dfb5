add_executable(dmesh main.cpp)
target_link_libraries(dmesh PRIVATE dmesh_mesher dmesh_solver)
set_target_properties(dmesh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
