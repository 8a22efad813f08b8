# Image-regression tests: scene x CLI arguments x tolerance, each its own ctest entry.
#
# Metric: OpenImageIO's compare on the 8-bit PNG read as float in [0,1]: RMSE over all pixels and channels, the
# largest absolute channel difference, and the fraction of pixels with a channel off by more than 3/255.
# Default limits, and why: the same build on the same CPU family reproduces the references bit for bit (the
# renderer is deterministic for any thread count). The limits admit what another toolchain or libm may change:
# expf/powf/log1p differing in the last ulp and FMA contraction move a surface crossing by a sub-voxel amount,
# which flips a few edge pixels by up to ~0.1 but leaves the RMSE under 0.3/255. A real regression (a wrong
# normal, a shifted camera, lost samples, a wrong opacity correction) moves many pixels by more than 3/255.
set(default_rmse 0.003)
set(default_max_abs 0.15)
set(default_pixel_threshold 0.0118)   # 3/255
set(default_fail_fraction 0.002)      # 0.2% of the pixels

# The GL cases (GL in volren_image_test), and why: on llvmpipe (Mesa, EGL or OSMesa) every GL case reproduces its
# reference bit for bit (measured RMSE 0, max 0, no pixel over 3/255 on all 21 cases; docs/testing.md), so nothing
# like the CPU's cross-toolchain allowance is needed. What is left is a margin for another Mesa or LLVM
# build rounding a blend or a texture filter differently: 1/255-level noise (RMSE 0.001 is 0.26/255 over the image),
# up to a dozen edge pixels moved by a silhouette shift (13 pixels are 0.02% of 256 x 256), each by less than 0.05.
# A local bug of 100 pixels (0.15% of 256 x 256) fails the fraction; image_compare_test checks exactly that.
set(gl_rmse 0.001)
set(gl_max_abs 0.05)
set(gl_fail_fraction 0.0002)          # 0.02% of the pixels: 13 of 256 x 256

add_executable(volren_image_compare ${PROJECT_SOURCE_DIR}/tests/tools/image_compare.cpp)
target_link_libraries(volren_image_compare PRIVATE volren_warnings PkgConfig::OpenImageIO CLI11::CLI11)

set(scenes ${PROJECT_SOURCE_DIR}/datasets/scenes)
set(local_scenes ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(bless_commands)

# volren_image_test(NAME SCENE [GL] [ARGS "..."] [RMSE r] [MAX_ABS m] [FAIL_FRACTION f] [REASON "why these limits"])
function(volren_image_test name scene)
  cmake_parse_arguments(PARSE_ARGV 2 case "GL" "ARGS;RMSE;MAX_ABS;FAIL_FRACTION;REASON" "")
  set(limits default)
  if(case_GL)
    set(limits gl)
  endif()
  foreach(field RMSE MAX_ABS FAIL_FRACTION)
    if(NOT DEFINED case_${field})
      string(TOLOWER ${field} lower)
      set(case_${field} ${${limits}_${lower}})
    endif()
  endforeach()
  set(common -DVOLREN=$<TARGET_FILE:volren> -DCOMPARE=$<TARGET_FILE:volren_image_compare> -DSCENE=${scene}
             -DNAME=${name} "-DARGS=${case_ARGS}" -DREFERENCE_DIR=${PROJECT_SOURCE_DIR}/tests/references
             -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${name} -DMAX_RMSE=${case_RMSE} -DMAX_ABS=${case_MAX_ABS}
             -DPIXEL_THRESHOLD=${default_pixel_threshold} -DMAX_FAIL_FRACTION=${case_FAIL_FRACTION})
  add_test(NAME image.${name} COMMAND ${CMAKE_COMMAND} ${common} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_image_test.cmake)
  set_tests_properties(image.${name} PROPERTIES LABELS image TIMEOUT 300)
  if(case_GL)
    # Without a GL 4.5 context the CLI says so in one line: the case is skipped, not passed.
    set_tests_properties(image.${name} PROPERTIES LABELS "image;gl" SKIP_REGULAR_EXPRESSION "no OpenGL 4.5 context")
  endif()
  set(bless_commands ${bless_commands} COMMAND ${CMAKE_COMMAND} ${common} -DBLESS=ON
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/run_image_test.cmake PARENT_SCOPE)
endfunction()

# The comparison rule itself: a deliberate local bug must fail the GL limits (and is shown to pass the former ones).
add_executable(image_compare_test ${PROJECT_SOURCE_DIR}/tests/tools/image_compare_test.cpp)
target_link_libraries(image_compare_test PRIVATE volren_warnings PkgConfig::OpenImageIO GTest::gtest GTest::gtest_main)
target_compile_definitions(image_compare_test PRIVATE
  VOLREN_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/references" GL_RMSE=${gl_rmse} GL_MAX_ABS=${gl_max_abs}
  GL_FAIL_FRACTION=${gl_fail_fraction} PIXEL_THRESHOLD=${default_pixel_threshold} DEFAULT_RMSE=${default_rmse}
  DEFAULT_MAX_ABS=${default_max_abs} DEFAULT_FAIL_FRACTION=${default_fail_fraction})
gtest_discover_tests(image_compare_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS image TIMEOUT 60)

set(small "--set image.width=256 --set image.height=256")
volren_image_test(engine_like_shaded ${scenes}/engine_like.json ARGS "${small}")
volren_image_test(engine_like_unshaded_nearest ${scenes}/engine_like.json
                  ARGS "${small} --set shading=none --set filter=nearest")
volren_image_test(marschner_lobb ${scenes}/marschner_lobb.json ARGS "${small}")
volren_image_test(marschner_lobb_sobel_perspective ${scenes}/marschner_lobb.json
                  ARGS "${small} --set gradient=sobel --set camera.projection=perspective --set camera.elevation=60")
volren_image_test(mni_head ${scenes}/mni_head.json ARGS "${small}")
volren_image_test(mni_head_step_2_voxels ${scenes}/mni_head.json ARGS "${small} --set sampling.step=2"
                  RMSE 0.004 REASON "a coarse step makes edge crossings more sensitive to the last ulp")
volren_image_test(mni_side_perspective ${local_scenes}/mni_side_perspective.json)
volren_image_test(sphere_anisotropic ${local_scenes}/sphere_anisotropic.json)

# Every classification pipeline x every transfer function type it supports, on engine_like; and each pipeline on
# the MNI head. preintegrated takes 1d functions only (a 2D one is an error, tested in pipelines_test).
set(engine_scenes "1d=${scenes}/engine_like.json" "isovalue=${scenes}/engine_isovalue_contours.json"
                  "regions=${scenes}/engine_region_boundaries.json" "widgets=${scenes}/engine_2d_widgets.json")
foreach(classification pre pre_grey post preintegrated)
  foreach(entry ${engine_scenes})
    string(REPLACE "=" ";" pair ${entry})
    list(GET pair 0 function)
    list(GET pair 1 scene)
    if(classification STREQUAL "preintegrated" AND NOT function STREQUAL "1d")
      continue()
    endif()
    volren_image_test(engine_${function}_${classification} ${scene}
                      ARGS "${small} --set classification=${classification}")
  endforeach()
  volren_image_test(mni_head_${classification} ${scenes}/mni_head.json ARGS "${small} --set classification=${classification}")
endforeach()
volren_image_test(engine_like_tricubic_bspline ${scenes}/engine_like.json ARGS "${small} --set filter=tricubic_bspline")
volren_image_test(marschner_lobb_catmull_rom ${scenes}/marschner_lobb.json ARGS "${small} --set filter=catmull_rom")
volren_image_test(marschner_lobb_zucker_hummel_jitter ${scenes}/marschner_lobb.json
                  ARGS "${small} --set gradient=zucker_hummel --set sampling.jitter=true")

# The OpenGL renderers (llvmpipe under EGL or OSMesa here, a GPU where there is one).
if(VOLREN_WITH_GL)
  foreach(renderer gl2d gl3d)
    volren_image_test(engine_like_${renderer} ${scenes}/engine_like.json GL ARGS "${small} --renderer ${renderer}")
    volren_image_test(mni_head_${renderer} ${scenes}/mni_head.json GL ARGS "${small} --renderer ${renderer}")
    volren_image_test(marschner_lobb_${renderer} ${scenes}/marschner_lobb.json GL ARGS "${small} --renderer ${renderer}")
  endforeach()
  volren_image_test(engine_isovalue_gl3d ${scenes}/engine_isovalue_contours.json GL ARGS "${small} --renderer gl3d")
  volren_image_test(engine_widgets_gl3d ${scenes}/engine_2d_widgets.json GL ARGS "${small} --renderer gl3d")
  volren_image_test(engine_like_gl3d_preintegrated ${scenes}/engine_like.json GL
                    ARGS "${small} --renderer gl3d --set classification=preintegrated")
  volren_image_test(mni_side_perspective_gl3d ${local_scenes}/mni_side_perspective.json GL ARGS "--renderer gl3d")
  volren_image_test(engine_like_gl2d_interpolated ${scenes}/engine_like.json GL
                    ARGS "${small} --renderer gl2d --set gl.interpolate_slices=true")
  # glray: the GPU raycaster, one row per pipeline and filter it has (its agreement with the CPU is tested in
  # tests/gl/gl_raycaster_gl_test.cpp; these pin its own images).
  foreach(scene engine_like mni_head marschner_lobb)
    volren_image_test(${scene}_glray ${scenes}/${scene}.json GL ARGS "${small} --renderer glray")
  endforeach()
  volren_image_test(engine_isovalue_glray ${scenes}/engine_isovalue_contours.json GL ARGS "${small} --renderer glray")
  volren_image_test(engine_like_glray_preintegrated ${scenes}/engine_like.json GL
                    ARGS "${small} --renderer glray --set classification=preintegrated")
  volren_image_test(engine_like_glray_tricubic_bspline ${scenes}/engine_like.json GL
                    ARGS "${small} --renderer glray --set filter=tricubic_bspline")
  volren_image_test(mni_side_perspective_glray ${local_scenes}/mni_side_perspective.json GL ARGS "--renderer glray")
  # Shadows: gl3d's half-angle slicing with the light on the viewer's side (front to back) and from behind (back to
  # front), and glray's GPU-swept light volume (tests/gl/gl_shadows_gl_test.cpp checks them against a closed form and
  # the CPU; these pin their images).
  set(front_light "--set shadows=true --set shading.light=[0.6,0.5,0.6]")
  volren_image_test(default_gl3d_shadows_front ${scenes}/default.json GL ARGS "${small} --renderer gl3d ${front_light}")
  volren_image_test(default_gl3d_shadows_behind ${scenes}/default.json GL
                    ARGS "${small} --renderer gl3d --set shadows=true --set shading.light=[-0.9,0.2,0.4]")
  volren_image_test(default_glray_shadows ${scenes}/default.json GL ARGS "${small} --renderer glray ${front_light}")
endif()

add_custom_target(bless_references ${bless_commands} DEPENDS volren
                  COMMENT "Re-rendering the image-regression references into tests/references/")
