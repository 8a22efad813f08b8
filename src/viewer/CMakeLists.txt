# The viewer layer: only here are GLFW and Dear ImGui included.
find_package(glfw3 REQUIRED)
add_library(volren_glfw_context STATIC glfw_context.cpp)
target_include_directories(volren_glfw_context PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(volren_glfw_context PUBLIC volren::gl PRIVATE volren_warnings glfw)
set_target_properties(volren_glfw_context PROPERTIES POSITION_INDEPENDENT_CODE ON)

# `volren view` (docs/viewer.md): built when Debian's libimgui-dev (with its GLFW and OpenGL3 backends) is there.
pkg_check_modules(ImGui IMPORTED_TARGET imgui)
if(ImGui_FOUND)
  add_library(volren_viewer STATIC
    bindings.cpp
    camera_controller.cpp
    histogram.cpp
    progressive_renderer.cpp
    transfer_function_editor.cpp
    viewer_app.cpp
    viewer_panel.cpp
    viewer_script_runner.cpp
    viewer_script.cpp)
  target_include_directories(volren_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(volren_viewer PUBLIC volren_glfw_context volren::renderers volren::cpu volren::gl
                                      PRIVATE volren_warnings glfw PkgConfig::ImGui nlohmann_json::nlohmann_json)
  set(VOLREN_HAVE_VIEWER ON CACHE INTERNAL "the viewer is built")
else()
  message(STATUS "libimgui-dev not found: `volren view` is not built (./run installs it)")
  set(VOLREN_HAVE_VIEWER OFF CACHE INTERNAL "the viewer is built")
endif()
