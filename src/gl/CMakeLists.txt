# The OpenGL backend (volren::gl): headless contexts (OSMesa, EGL), the gl2d and gl3d slicing renderers and the
# glray raycaster.
#
# GL functions are loaded through one glad loader generated at build time by Debian's python3-glad, in its
# multi-context form (a table of function pointers per context, no global state), from whichever
# GetProcAddress the context provides. libOSMesa and libGL export the same symbols, so nothing links GL itself.
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)

# Debian's python3-glad is importable by the system interpreter, not necessarily by the first python3 on PATH.
find_program(VOLREN_GLAD_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VOLREN_GLAD_PYTHON)
  find_program(VOLREN_GLAD_PYTHON NAMES python3 REQUIRED)
endif()
execute_process(COMMAND ${VOLREN_GLAD_PYTHON} -c "import glad" RESULT_VARIABLE glad_missing OUTPUT_QUIET ERROR_QUIET)
if(glad_missing)
  message(FATAL_ERROR "${VOLREN_GLAD_PYTHON} cannot import glad: install python3-glad (./run does)")
endif()
set(glad_dir ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${glad_dir}/src/gl.c ${glad_dir}/include/glad/gl.h
  # --reproducible: use the spec bundled with glad instead of downloading it.
  COMMAND ${VOLREN_GLAD_PYTHON} -m glad --quiet --reproducible --api "gl:core=4.5" --extensions=
          --out-path ${glad_dir} c --mx
  COMMENT "Generating the GL 4.5 core loader with glad"
  VERBATIM)
add_library(volren_glad STATIC ${glad_dir}/src/gl.c)
target_include_directories(volren_glad PUBLIC $<BUILD_INTERFACE:${glad_dir}/include>)
set_target_properties(volren_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Shaders are embedded at build time: each shaders/*.glsl becomes a string in shader_sources.cpp.
file(GLOB shader_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(shader_cpp ${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp)
list(JOIN shader_files "|" shader_list)  # "|" survives add_custom_command where ";" would split the argument
add_custom_command(
  OUTPUT ${shader_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${shader_cpp} "-DSHADERS=${shader_list}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

add_library(volren_gl SHARED
  context_osmesa.cpp
  context_egl.cpp
  gl_context.cpp
  gl_renderer.cpp
  slicing_renderer.cpp
  stack_renderer.cpp
  view_slice_renderer.cpp
  gl_raycaster.cpp
  gl_resources.cpp
  gl_program.cpp
  gl_presenter.cpp
  slice_geometry.cpp
  half_angle.cpp
  light_volume.cpp
  preintegration_buffers.cpp
  ${shader_cpp})
add_library(volren::gl ALIAS volren_gl)
set_target_properties(volren_gl PROPERTIES OUTPUT_NAME volren_gl EXPORT_NAME gl)
target_include_directories(volren_gl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(volren_gl PUBLIC volren::core PRIVATE volren_warnings volren_glad PkgConfig::OSMesa PkgConfig::EGL)
install(TARGETS volren_gl EXPORT volrenTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${shader_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/volren/shaders)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/volren/gl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/volren)
