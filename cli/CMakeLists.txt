find_package(CLI11 CONFIG REQUIRED)
add_executable(dmesh main.cpp view.cpp compare.cpp check.cpp)
target_link_libraries(dmesh PRIVATE dmesh_mesher dmesh_solver dmesh_viewer nlohmann_json::nlohmann_json
                      CLI11::CLI11)
set_target_properties(dmesh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
