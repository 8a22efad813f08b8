# Benchmark programs (run by ./run bench NAME, never by ctest). Built with the project so that they cannot rot.

find_package(CLI11 REQUIRED)

# The peer for the side-by-side race (bench/vtk_race.py): Debian's VTK 9.1 rendering modules.
# VTK with the rendering modules is found by the top-level CMakeLists.txt (VOLREN_BUILD_BENCH).
add_executable(volren_peer_vtk peer_vtk/peer_vtk.cpp)
target_link_libraries(volren_peer_vtk PRIVATE volren::core volren_warnings CLI11::CLI11 nlohmann_json::nlohmann_json
                      VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingVolumeOpenGL2)
vtk_module_autoinit(TARGETS volren_peer_vtk
                    MODULES VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingVolumeOpenGL2)

# The blend modes' surface position and frame times (bench/blend_modes.cpp; ./run bench blend_modes).
add_executable(volren_blend_modes blend_modes.cpp)
target_link_libraries(volren_blend_modes PRIVATE volren::cpu volren_warnings CLI11::CLI11)
