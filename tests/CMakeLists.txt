find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per test file; each test case becomes its own ctest entry.
function(volren_add_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE volren::core volren_warnings GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
  target_compile_definitions(${name} PRIVATE VOLREN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             VOLREN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # VOLREN_TEST_LABELS (set by the caller) labels every case, e.g. "gl" for tests that open a GL context.
  if(VOLREN_TEST_LABELS)
    # A GL test without a context skips (GTEST_SKIP): ctest reports it skipped, not passed.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS "${VOLREN_TEST_LABELS}"
                         SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  else()
    # Likewise a CPU test that skips (a known failure it names, e.g. max_error_test's held-out model bound).
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300
                         SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  endif()
endfunction()

volren_add_unit_test(volume_test core/volume_test.cpp)
volren_add_unit_test(image_test core/image_test.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/volume_io_test.cpp)
  volren_add_unit_test(volume_io_test core/volume_io_test.cpp)
endif()
volren_add_unit_test(transfer_function_test core/transfer_function_test.cpp)
volren_add_unit_test(gradient_test core/gradient_test.cpp)
volren_add_unit_test(transfer_function_2d_test core/transfer_function_2d_test.cpp)
volren_add_unit_test(preintegration_table_test core/preintegration_table_test.cpp)
volren_add_unit_test(ray_test core/ray_test.cpp)
volren_add_unit_test(camera_test core/camera_test.cpp)
volren_add_unit_test(scene_test core/scene_test.cpp)
volren_add_unit_test(vtk_glue_test core/vtk_glue_test.cpp)
target_link_libraries(vtk_glue_test PRIVATE VTK::CommonCore)
volren_add_unit_test(renderer_capabilities_test core/renderer_capabilities_test.cpp)
volren_add_unit_test(classification_tables_test core/classification_tables_test.cpp)
volren_add_unit_test(prepared_volume_test core/prepared_volume_test.cpp)
volren_add_unit_test(bricked_volume_test core/bricked_volume_test.cpp)
volren_add_unit_test(volume_convert_test core/volume_convert_test.cpp)
target_link_libraries(volume_convert_test PRIVATE ZLIB::ZLIB)
volren_add_unit_test(paraview_preset_test core/paraview_preset_test.cpp)
volren_add_unit_test(scene_writer_test core/scene_writer_test.cpp)
target_link_libraries(scene_writer_test PRIVATE volren::cpu)
volren_add_unit_test(raycaster_cancel_test cpu/raycaster_cancel_test.cpp)
target_link_libraries(raycaster_cancel_test PRIVATE volren::cpu)
volren_add_unit_test(renderer_interface_test cpu/renderer_interface_test.cpp)
target_link_libraries(renderer_interface_test PRIVATE volren::cpu volren::renderers)
# The SIMD packet kernel against the scalar one, bit for bit, on each width the CPU runs.
volren_add_unit_test(packet_kernel_test cpu/packet_kernel_test.cpp)
target_link_libraries(packet_kernel_test PRIVATE volren::cpu hwy::hwy)
# A volume read in place, in bricks, against the same volume in memory, bit for bit (issue 17).
volren_add_unit_test(bricked_render_test cpu/bricked_render_test.cpp)
target_link_libraries(bricked_render_test PRIVATE volren::cpu)
# Cropping and clipping: untouched rays bit-identical, skipping and threads, no shadow from cut-away voxels (issue 18).
volren_add_unit_test(cut_test cpu/cut_test.cpp)
target_link_libraries(cut_test PRIVATE volren::cpu)
volren_add_unit_test(raycaster_test cpu/raycaster_test.cpp)
target_link_libraries(raycaster_test PRIVATE volren::cpu)
volren_add_unit_test(effects_test cpu/effects_test.cpp)
target_link_libraries(effects_test PRIVATE volren::cpu)
# Shadows against a brute-force eq. 3.7 (a ray to the light per sample): tests/support/shadow_reference.h.
volren_add_unit_test(shadows_reference_test cpu/shadows_reference_test.cpp)
target_link_libraries(shadows_reference_test PRIVATE volren::cpu)
# Turned volumes (a direction matrix): twins, a chord closed form and a projected point (support/turned_volume.h).
volren_add_unit_test(orientation_test cpu/orientation_test.cpp)
target_link_libraries(orientation_test PRIVATE volren::cpu)
volren_add_unit_test(max_error_test cpu/max_error_test.cpp)
target_link_libraries(max_error_test PRIVATE volren::cpu)
# Files written by other libraries at test time (tests/interop/CMakeLists.txt).
add_subdirectory(interop)

find_package(CLI11 REQUIRED)
add_subdirectory(image)
add_subdirectory(cli)
add_subdirectory(package)
volren_add_unit_test(pipelines_test cpu/pipelines_test.cpp)
target_link_libraries(pipelines_test PRIVATE volren::cpu)
volren_add_unit_test(slice_geometry_test gl/slice_geometry_test.cpp ${PROJECT_SOURCE_DIR}/src/gl/slice_geometry.cpp)
target_include_directories(slice_geometry_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
volren_add_unit_test(half_angle_test gl/half_angle_test.cpp ${PROJECT_SOURCE_DIR}/src/gl/half_angle.cpp
                     ${PROJECT_SOURCE_DIR}/src/gl/slice_geometry.cpp)
target_include_directories(half_angle_test PRIVATE ${PROJECT_SOURCE_DIR}/src)

if(VOLREN_WITH_GL)
  # Needs a GL context: skipped (not passed) without one.
  add_executable(gl_renderer_gl_test gl/gl_renderer_gl_test.cpp)
  target_include_directories(gl_renderer_gl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
  target_link_libraries(gl_renderer_gl_test PRIVATE volren::gl volren::cpu volren_warnings GTest::gtest GTest::gtest_main)
  target_compile_definitions(gl_renderer_gl_test PRIVATE VOLREN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # bench/scenes
  gtest_discover_tests(gl_renderer_gl_test DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS gl SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()

if(VOLREN_WITH_GL)
  # gl3d's half-angle shadows against a closed form and the CPU; skipped (not passed) without a GL context.
  add_executable(gl_shadows_gl_test gl/gl_shadows_gl_test.cpp)
  target_include_directories(gl_shadows_gl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
  target_link_libraries(gl_shadows_gl_test PRIVATE volren::gl volren::cpu volren_warnings GTest::gtest GTest::gtest_main)
  gtest_discover_tests(gl_shadows_gl_test DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS gl SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

  # glray against the CPU raycaster; skipped (not passed) without a GL context.
  add_executable(gl_raycaster_gl_test gl/gl_raycaster_gl_test.cpp)
  target_include_directories(gl_raycaster_gl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
  target_link_libraries(gl_raycaster_gl_test PRIVATE volren::gl volren::cpu volren_warnings GTest::gtest GTest::gtest_main)
  gtest_discover_tests(gl_raycaster_gl_test DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS gl SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()

if(VOLREN_WITH_GL)
  # Tests needing a GL 4.5 context (EGL or OSMesa), one binary per file; skipped (not passed) without a context.
  function(volren_add_gl_test name)
    add_executable(${name} gl/${name}.cpp)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
    target_link_libraries(${name} PRIVATE volren::gl volren::cpu volren_warnings GTest::gtest GTest::gtest_main)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 300 LABELS gl SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  endfunction()
  # Slabs along each pixel's own ray (perspective, oblique views) against the chord closed form.
  volren_add_gl_test(gl_slab_path_gl_test)
  # Turned volumes (a direction matrix) on gl2d, gl3d and glray: twins, a chord closed form, a projected point.
  volren_add_gl_test(gl_orientation_gl_test)
  # Opaque samples and zero-length segments: every renderer, classification and optical model stays finite.
  volren_add_gl_test(gl_finite_gl_test)
  # Precision limits: MIP's maximum in the render target.
  volren_add_gl_test(gl_precision_gl_test)
  # gl3d and glray shadows against a brute-force eq. 3.7 (tests/support/shadow_reference.h).
  volren_add_gl_test(gl_shadows_reference_gl_test)
  # Every combination the capability table allows renders on gl2d, gl3d and glray; the rest is refused with its message.
  volren_add_gl_test(gl_capabilities_gl_test)
  target_link_libraries(gl_capabilities_gl_test PRIVATE volren::renderers)
endif()

if(VOLREN_WITH_GL)
  # A window context needs a display: run under xvfb-run when there is none (xvfb comes with ./run's packages).
  add_executable(glfw_context_gl_test gl/glfw_context_gl_test.cpp)
  target_include_directories(glfw_context_gl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
  target_link_libraries(glfw_context_gl_test PRIVATE volren_glfw_context volren::gl volren_warnings GTest::gtest
                                                     GTest::gtest_main)
  find_program(VOLREN_XVFB_RUN xvfb-run)
  if(VOLREN_XVFB_RUN)
    add_test(NAME glfw_context_gl_test COMMAND ${VOLREN_XVFB_RUN} -a $<TARGET_FILE:glfw_context_gl_test>)
  else()
    add_test(NAME glfw_context_gl_test COMMAND glfw_context_gl_test)
  endif()
  set_tests_properties(glfw_context_gl_test PROPERTIES LABELS gl TIMEOUT 120 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
volren_add_unit_test(shading_test cpu/shading_test.cpp)
target_include_directories(shading_test PRIVATE ${PROJECT_SOURCE_DIR}/src/cpu)  # the internal shading.h
volren_add_unit_test(reconstruction_test cpu/reconstruction_test.cpp)
target_include_directories(reconstruction_test PRIVATE ${PROJECT_SOURCE_DIR}/src/cpu)  # the internal reconstruction.h
volren_add_unit_test(opacity_ratio_test cpu/opacity_ratio_test.cpp)  # the internal raycaster_data.h
target_include_directories(opacity_ratio_test PRIVATE ${PROJECT_SOURCE_DIR}/src/cpu ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(opacity_ratio_test PRIVATE volren::cpu)
if(VOLREN_WITH_GL AND VOLREN_HAVE_VIEWER)
  add_subdirectory(viewer)
endif()
volren_add_unit_test(determinism_test cpu/determinism_test.cpp)
target_link_libraries(determinism_test PRIVATE volren::cpu)

# A test of every renderer, labelled gl, whose GL cases skip themselves without a context.
function(volren_add_all_renderers_test name source)
  set(VOLREN_TEST_LABELS gl)  # a single label: gtest_discover_tests splits lists in PROPERTIES
  volren_add_unit_test(${name} ${source})
  target_link_libraries(${name} PRIVATE volren::cpu)
  if(VOLREN_WITH_GL)
    target_link_libraries(${name} PRIVATE volren::gl)
    target_compile_definitions(${name} PRIVATE VOLREN_WITH_GL=1)
  endif()
endfunction()
# VTK's blend modes against closed forms (issue 18): cpu, and the slicers where they take the mode.
volren_add_all_renderers_test(blend_modes_test stability/blend_modes_test.cpp)
# Gradient opacity (issue 18): its law, and a ramp against the transfer function that carries it, on every renderer.
volren_add_all_renderers_test(gradient_opacity_test stability/gradient_opacity_test.cpp)
# The numerical stability suite.
volren_add_all_renderers_test(stability_test stability/stability_test.cpp)
# The generated sweep of lattices, opacities, pipelines, optical models and renderers; its GL case is skipped (not
# passed) without a context.
add_executable(stability_sweep_test stability/stability_sweep_test.cpp)
target_include_directories(stability_sweep_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
target_link_libraries(stability_sweep_test PRIVATE volren::cpu volren_warnings GTest::gtest GTest::gtest_main)
if(VOLREN_WITH_GL)
  target_link_libraries(stability_sweep_test PRIVATE volren::gl)
  target_compile_definitions(stability_sweep_test PRIVATE VOLREN_WITH_GL=1)
endif()
gtest_discover_tests(stability_sweep_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 900 LABELS gl SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
volren_add_unit_test(fuzz_regression_test core/fuzz_regression_test.cpp)

# The VTK peer of the benchmarks (bench/peer_vtk) must render the scene volren renders. Unshaded, both mappers
# agree with volren to within the renderers' sampling differences (measured on engine_like at 128x128, RGBA:
# RMSE 0.013 fixed point, 0.002 GPU); shaded, only the GPU mapper's lighting matches volren's Blinn-Phong closely
# (RMSE 0.013; the fixed-point mapper's quantised-normal shading is darker, RMSE 0.08: docs/vtk-race.md).
if(VOLREN_BUILD_BENCH AND VOLREN_XVFB_RUN)
  set(peer_scene ${PROJECT_SOURCE_DIR}/datasets/scenes/engine_like.json)
  foreach(case "fixed;unshaded;shading=none;0.02;0.35" "gpu;unshaded;shading=none;0.006;0.1"
               "gpu;shaded;image.width=128;0.03;0.3")
    list(GET case 0 mapper)
    list(GET case 1 name)
    list(GET case 2 extra)
    list(GET case 3 max_rmse)
    list(GET case 4 max_abs)
    add_test(NAME bench.peer_vtk_${mapper}_${name}
             COMMAND ${CMAKE_COMMAND} -DVOLREN=$<TARGET_FILE:volren> -DPEER=$<TARGET_FILE:volren_peer_vtk>
                     -DCOMPARE=$<TARGET_FILE:volren_image_compare> -DXVFB_RUN=${VOLREN_XVFB_RUN} -DSCENE=${peer_scene}
                     -DMAPPER=${mapper} "-DSETS=image.width=128\\;image.height=128\\;${extra}"
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/bench/${mapper}_${name} -DMAX_RMSE=${max_rmse}
                     -DMAX_ABS=${max_abs} -P ${CMAKE_CURRENT_SOURCE_DIR}/bench/peer_vtk_test.cmake)
    set_tests_properties(bench.peer_vtk_${mapper}_${name} PROPERTIES LABELS gl TIMEOUT 300)
  endforeach()
endif()


# The tree stays formatted with its own .clang-format (tests/format_check.cmake); skipped without clang-format-14.
find_program(VOLREN_CLANG_FORMAT clang-format-14)
add_test(NAME format.clang_format
         COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${VOLREN_CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/format_check.cmake)
set_tests_properties(format.clang_format PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
