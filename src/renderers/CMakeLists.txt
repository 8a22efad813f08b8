# The layer above the renderers: the factory that makes the one a scene names (CLI and viewer use it).
add_library(volren_renderers SHARED make_renderer.cpp)
add_library(volren::renderers ALIAS volren_renderers)
set_target_properties(volren_renderers PROPERTIES EXPORT_NAME renderers)
target_link_libraries(volren_renderers PUBLIC volren::core PRIVATE volren::cpu volren_warnings)
if(VOLREN_WITH_GL)
  target_link_libraries(volren_renderers PRIVATE volren::gl)
  target_compile_definitions(volren_renderers PRIVATE VOLREN_WITH_GL=1)
else()
  target_compile_definitions(volren_renderers PRIVATE VOLREN_WITH_GL=0)
endif()
install(TARGETS volren_renderers EXPORT volrenTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/volren/renderers DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/volren)
