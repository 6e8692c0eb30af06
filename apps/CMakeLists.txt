add_library(slurry_app STATIC common_keys.cpp advect_scene.cpp ns_scene.cpp granular_scene.cpp chute_scene.cpp chute_diagnostics.cpp mill_scene.cpp models.cpp restart.cpp driver.cpp info.cpp)
target_link_libraries(slurry_app PUBLIC slurry_solvers)

add_executable(slurry main.cpp)
target_link_libraries(slurry PRIVATE slurry_app CLI11::CLI11)
