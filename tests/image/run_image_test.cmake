# One image-regression case: render a scene through the CLI, compare with tests/references/NAME.png.
# Called by ctest with -DVOLREN=... -DCOMPARE=... -DSCENE=... -DNAME=... -DARGS=... -DREFERENCE_DIR=...
#   -DWORK_DIR=... -DMAX_RMSE=... -DMAX_ABS=... -DPIXEL_THRESHOLD=... -DMAX_FAIL_FRACTION=... [-DBLESS=ON]
# On failure the rendered image (NAME.actual.png) and the diff (NAME.diff.png) stay in WORK_DIR, next to the log.
# A missing reference fails and leaves the candidate; `./run bless` writes references deliberately.
file(MAKE_DIRECTORY ${WORK_DIR})
set(actual ${WORK_DIR}/${NAME}.actual.png)
set(reference ${REFERENCE_DIR}/${NAME}.png)
separate_arguments(extra_args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${VOLREN} render ${SCENE} -o ${actual} --quiet ${extra_args}
                RESULT_VARIABLE render_result ERROR_VARIABLE render_error)
if(NOT render_result EQUAL 0)
  message(FATAL_ERROR "render failed (${render_result}): ${render_error}")
endif()
if(BLESS)
  file(COPY_FILE ${actual} ${reference})
  message(STATUS "blessed ${reference}")
  return()
endif()
if(NOT EXISTS ${reference})
  message(FATAL_ERROR "no reference ${reference}; the candidate is ${actual} (run ./run bless to accept it)")
endif()
execute_process(COMMAND ${COMPARE} --reference ${reference} --actual ${actual} --diff ${WORK_DIR}/${NAME}.diff.png
                        --max-rmse ${MAX_RMSE} --max-abs ${MAX_ABS} --pixel-threshold ${PIXEL_THRESHOLD}
                        --max-fail-fraction ${MAX_FAIL_FRACTION}
                RESULT_VARIABLE compare_result)
if(NOT compare_result EQUAL 0)
  message(FATAL_ERROR "image differs from ${reference}; actual: ${actual}, diff: ${WORK_DIR}/${NAME}.diff.png")
endif()
file(REMOVE ${actual})
