# The interactive viewer, scripted under Xvfb (started by each test through xvfb-run): screenshots against
# references, states that must give the same image, and the saved scene re-rendered by `volren render`.
#
# Screenshot metric and limits: as tests/image (RMSE, largest channel difference, fraction of pixels off by more than
# 3/255), with the same defaults and for the same reason: the renderers are deterministic, so the same build
# reproduces the references bit for bit, and the limits admit only another toolchain's last-ulp differences.
# A screenshot is the volume image at full quality (the script waits for progressive refinement to finish), not the
# window: ImGui's panel is not part of what is tested against references.
#
# Saved scene vs last screenshot: measured identical (RMSE 0, max 0) for cpu, gl2d and gl3d on llvmpipe; the viewer
# draws gl2d/gl3d in a GLX context and `volren render` in EGL/OSMesa, so the limit allows 1/255 of rounding.
set(viewer_max_rmse 0.003)
set(viewer_max_abs 0.15)
set(saved_max_rmse 0.002)
set(saved_max_abs 0.0040)  # 1/255

find_program(VOLREN_XVFB_RUN xvfb-run)
set(viewer_bless_commands)
# Each test starts its X server search at its own display number: xvfb-run -a alone races when two tests start
# at once (both take the same free number, and one fails while cleaning up).
set(viewer_display 140)

# volren_viewer_test(NAME SCRIPT SHOTS a b ... [SAME x=y ...] [SAME_TEXT file=file ...] [WIDTH w] [HEIGHT h]
#                    [SCENE file in data/, default engine_small.json])
function(volren_viewer_test name script)
  cmake_parse_arguments(PARSE_ARGV 2 case "" "WIDTH;HEIGHT;SCENE" "SHOTS;SAME;SAME_TEXT")
  if(NOT case_SCENE)
    set(case_SCENE engine_small.json)
  endif()
  if(NOT case_WIDTH)
    set(case_WIDTH 720)
  endif()
  if(NOT case_HEIGHT)
    set(case_HEIGHT 400)
  endif()
  # Commas: a ';' would split the arguments of the bless target's command line.
  string(REPLACE ";" "," shots "${case_SHOTS}")
  string(REPLACE ";" "," same "${case_SAME}")
  string(REPLACE ";" "," same_text "${case_SAME_TEXT}")
  set(common -DVOLREN=$<TARGET_FILE:volren> -DCOMPARE=$<TARGET_FILE:volren_image_compare> -DXVFB_RUN=${VOLREN_XVFB_RUN}
             -DNAME=${name} -DSCENE=${case_SCENE} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/scripts/${script}
             -DDATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
             -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${name} -DREFERENCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/references
             "-DSHOTS=${shots}" "-DSAME=${same}" "-DSAME_TEXT=${same_text}" -DWIDTH=${case_WIDTH} -DHEIGHT=${case_HEIGHT}
             -DMAX_RMSE=${viewer_max_rmse} -DMAX_ABS=${viewer_max_abs} -DPIXEL_THRESHOLD=0.0118 -DMAX_FAIL_FRACTION=0.002
             -DSAVED_MAX_RMSE=${saved_max_rmse} -DSAVED_MAX_ABS=${saved_max_abs})
  math(EXPR display "${viewer_display} + 1")
  set(viewer_display ${display} PARENT_SCOPE)
  list(APPEND common -DDISPLAY_NUMBER=${display})
  add_test(NAME viewer.${name} COMMAND ${CMAKE_COMMAND} ${common} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_viewer_test.cmake)
  # Without a display or a GL 4.5 context the viewer says so in one line: a skip, not a pass.
  set_tests_properties(viewer.${name} PROPERTIES LABELS "viewer;gl" TIMEOUT 600
                       SKIP_REGULAR_EXPRESSION "glfw: cannot initialise|cannot open a window with an OpenGL 4.5")
  set(viewer_bless_commands ${viewer_bless_commands} COMMAND ${CMAKE_COMMAND} ${common} -DBLESS=ON
                            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_viewer_test.cmake PARENT_SCOPE)
endfunction()

volren_viewer_test(cpu_orbit_tf cpu_orbit_tf.json
                   SHOTS initial orbited tf_edited preintegrated_unshaded last)
volren_viewer_test(gl_renderers gl_renderers.json SHOTS gl3d gl2d cpu last)
volren_viewer_test(bad_input bad_input.json SHOTS last SAME before=last)
volren_viewer_test(preset_resize preset_resize.json SHOTS preset reimported last SAME edited=reimported
                   WIDTH 680 HEIGHT 360)
volren_viewer_test(mouse mouse.json SHOTS orbit before_tf tf_mouse last SAME before_tf=last)
volren_viewer_test(keys keys.json SHOTS unshaded gl2d preintegrated last SAME initial=reset
                   SAME_TEXT saved.json=engine_small.viewer.json)
volren_viewer_test(time_slider time_slider.json SCENE series.json SHOTS frame0 frame1 gl3d_frame2 last
                   SAME frame1=last frame1=known_frame1)
volren_viewer_test(controls controls.json SHOTS cut last)
volren_viewer_test(gradient_opacity gradient_opacity.json SHOTS modulated last)
add_custom_target(bless_viewer_references ${viewer_bless_commands} DEPENDS volren volren_image_compare
                  COMMENT "Re-recording the viewer test references into tests/viewer/references/")

# The command line: --help lists every binding; bad input is one line and exit 1 before any window opens.
set(cli ${CMAKE_COMMAND} -DVOLREN=$<TARGET_FILE:volren>)
set(cli_script -P ${CMAKE_CURRENT_SOURCE_DIR}/run_viewer_cli_test.cmake)  # last: cmake reads -D only before -P
add_test(NAME viewer.help_lists_bindings COMMAND ${cli} -DCASE=help -DSOURCE=${PROJECT_SOURCE_DIR}/src/viewer/bindings.cpp ${cli_script})
add_test(NAME viewer.missing_scene COMMAND ${cli} -DCASE=missing_scene ${cli_script})
add_test(NAME viewer.bad_scene COMMAND ${cli} -DCASE=bad_scene -DDATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data ${cli_script})
add_test(NAME viewer.bad_script COMMAND ${cli} -DCASE=bad_script -DDATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data
                                        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/bad_script ${cli_script})
add_test(NAME viewer.no_display COMMAND ${cli} -DCASE=no_display -DDATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data ${cli_script})
if(VOLREN_XVFB_RUN)
  # Mesa capped at OpenGL 3.3: the 4.5 core context is refused, and the viewer says so in one line.
  add_test(NAME viewer.unsupported_gl COMMAND ${cli} -DCASE=unsupported_gl -DXVFB_RUN=${VOLREN_XVFB_RUN} -DDISPLAY_NUMBER=170
                                              -DDATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data ${cli_script})
endif()
set_tests_properties(viewer.help_lists_bindings viewer.missing_scene viewer.bad_scene viewer.bad_script
                     viewer.no_display PROPERTIES LABELS viewer TIMEOUT 120)
if(VOLREN_XVFB_RUN)
  add_test(NAME viewer.refused_scene COMMAND ${cli} -DCASE=refused_scene -DXVFB_RUN=${VOLREN_XVFB_RUN} -DDISPLAY_NUMBER=175
                                             -DDATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data ${cli_script})
  set_tests_properties(viewer.unsupported_gl viewer.refused_scene PROPERTIES LABELS "viewer;gl" TIMEOUT 120)
endif()

# The parts that need no window (camera controller, progressive renderer, script reader, histograms).
add_executable(viewer_parts_test viewer_parts_test.cpp)
target_link_libraries(viewer_parts_test PRIVATE volren_viewer volren_warnings GTest::gtest GTest::gtest_main)
gtest_discover_tests(viewer_parts_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS viewer)
