# The viewer layer: only here are GLFW (and, with the viewer, Dear ImGui) included.
find_package(glfw3 REQUIRED)
add_library(volren_glfw_context STATIC glfw_context.cpp)
target_include_directories(volren_glfw_context PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(volren_glfw_context PUBLIC volren::gl PRIVATE volren_warnings glfw)
set_target_properties(volren_glfw_context PROPERTIES POSITION_INDEPENDENT_CODE ON)
