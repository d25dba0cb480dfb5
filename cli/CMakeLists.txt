find_package(CLI11 CONFIG REQUIRED)
add_executable(dmesh main.cpp view.cpp compare.cpp check.cpp export.cpp)
target_link_libraries(dmesh PRIVATE dmesh_warnings dmesh_io dmesh_mesher dmesh_solver dmesh_check
                      dmesh_viewer dmesh_viewer_page dmesh_pipeline dmesh_study nlohmann_json::nlohmann_json
                      CLI11::CLI11)
set_target_properties(dmesh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
