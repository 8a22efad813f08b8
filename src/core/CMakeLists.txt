# The VTK-backed reader (.vti) in its own target, behind io_common.h's load_vti: the only code that includes VTK.
add_library(volren_vtk_io STATIC io_vtk.cpp)
set_target_properties(volren_vtk_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(volren_vtk_io PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(volren_vtk_io PRIVATE volren_warnings glm::glm VTK::IOXML VTK::CommonCore VTK::CommonDataModel)

add_library(volren_core SHARED
  volume.cpp
  volume_grid.cpp
  volume_io.cpp
  voxel_file.cpp
  volume_convert.cpp
  bricked_volume.cpp
  io_common.cpp
  io_raw.cpp
  io_nrrd.cpp
  io_metaimage.cpp
  io_dicom.cpp
  io_nifti.cpp
  generators.cpp
  gradient.cpp
  transfer_function.cpp
  classification_table.cpp
  transfer_function_2d.cpp
  preintegration_table.cpp
  render_plan.cpp
  sampling_budget.cpp
  ray.cpp
  cut_region.cpp
  camera.cpp
  image.cpp
  render_settings.cpp
  renderer_kind.cpp
  renderer_capabilities.cpp
  renderer.cpp
  ray_sampling.cpp
  classification_tables.cpp
  gradient_opacity.cpp
  prepared_volume.cpp
  scene.cpp
  scene_file.cpp
  scene_json.cpp
  paraview_preset.cpp
  scene_writer.cpp
)
add_library(volren::core ALIAS volren_core)
if(VOLREN_STD_THREADS)
  target_compile_definitions(volren_core PRIVATE VOLREN_STD_THREADS=1)
endif()
set_target_properties(volren_core PROPERTIES OUTPUT_NAME volren_core EXPORT_NAME core)
target_include_directories(volren_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(volren_core
  PUBLIC glm::glm
  PRIVATE volren_warnings nlohmann_json::nlohmann_json PkgConfig::OpenImageIO ZLIB::ZLIB TBB::tbb
          volren_vtk_io gdcmMSFF)
install(TARGETS volren_core volren_warnings EXPORT volrenTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/volren/core DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/volren)
