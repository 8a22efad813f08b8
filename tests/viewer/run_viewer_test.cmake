# One scripted viewer run under Xvfb (docs/viewer.md, "Tests"). Called by ctest with
#   -DVOLREN=... -DCOMPARE=... -DXVFB_RUN=... -DNAME=... -DSCENE=... -DSCRIPT=... -DDATA_DIR=... -DWORK_DIR=...
#   -DREFERENCE_DIR=... -DSHOTS=a,b -DSAME=x=y,... -DSAME_TEXT=f=g,... -DWIDTH=... -DHEIGHT=... -DMAX_RMSE=... -DMAX_ABS=...
#   -DPIXEL_THRESHOLD=... -DMAX_FAIL_FRACTION=... -DSAVED_MAX_RMSE=... -DSAVED_MAX_ABS=... [-DBLESS=ON]
# 1. `volren view SCENE --script SCRIPT` in WORK_DIR (the script's paths are relative to it; DATA_DIR is copied in).
# 2. Each screenshot in SHOTS is compared with REFERENCE_DIR/NAME.<shot>.png (a missing one fails and leaves the
#    candidate; BLESS copies them there).
# 3. Each pair in SAME must match exactly: states the script expects to give the same image; each pair of files in
#    SAME_TEXT must have the same bytes (e.g. a scene saved by Ctrl+S and by save_scene).
# 4. The saved scene (saved.json) re-rendered through `volren render` is compared with last.png.
# On failure the actual and diff images stay in WORK_DIR.
string(REPLACE "," ";" SHOTS "${SHOTS}")
string(REPLACE "," ";" SAME "${SAME}")
string(REPLACE "," ";" SAME_TEXT "${SAME_TEXT}")
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
file(GLOB data_files ${DATA_DIR}/*)
file(COPY ${data_files} ${SOURCE_DIR}/datasets/presets/volren_presets.json DESTINATION ${WORK_DIR})
set(view_command ${VOLREN} view ${SCENE} --script ${SCRIPT} --width ${WIDTH} --height ${HEIGHT})
if(XVFB_RUN)
  # -a picks a free display; the screen is larger than any window the scripts open.
  set(view_command ${XVFB_RUN} -a -n ${DISPLAY_NUMBER} -s "-screen 0 1280x1024x24" ${view_command})
endif()
execute_process(COMMAND ${view_command} WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE view_result
                OUTPUT_VARIABLE view_output ERROR_VARIABLE view_error TIMEOUT 600)
if(NOT view_result EQUAL 0)
  # No display or no GL 4.5 context: the CLI says so in one line and the test reports a skip (the pattern is in
  # SKIP_REGULAR_EXPRESSION).
  message(FATAL_ERROR "volren view failed (${view_result}): ${view_error}${view_output}")
endif()

function(compare reference actual max_rmse max_abs)
  get_filename_component(stem ${actual} NAME_WE)
  execute_process(COMMAND ${COMPARE} --reference ${reference} --actual ${actual} --diff ${WORK_DIR}/${stem}.diff.png
                          --max-rmse ${max_rmse} --max-abs ${max_abs} --pixel-threshold ${PIXEL_THRESHOLD}
                          --max-fail-fraction ${MAX_FAIL_FRACTION}
                  RESULT_VARIABLE compare_result)
  if(NOT compare_result EQUAL 0)
    message(FATAL_ERROR "${actual} differs from ${reference}; diff: ${WORK_DIR}/${stem}.diff.png")
  endif()
endfunction()

foreach(shot ${SHOTS})
  set(reference ${REFERENCE_DIR}/${NAME}.${shot}.png)
  if(BLESS)
    file(COPY_FILE ${WORK_DIR}/${shot}.png ${reference})
    message(STATUS "blessed ${reference}")
    continue()
  endif()
  if(NOT EXISTS ${reference})
    message(FATAL_ERROR "no reference ${reference}; the candidate is ${WORK_DIR}/${shot}.png (./run bless accepts it)")
  endif()
  compare(${reference} ${WORK_DIR}/${shot}.png ${MAX_RMSE} ${MAX_ABS})
endforeach()
if(BLESS)
  return()
endif()

foreach(pair ${SAME})
  string(REPLACE "=" ";" pair ${pair})
  list(GET pair 0 first)
  list(GET pair 1 second)
  compare(${WORK_DIR}/${first}.png ${WORK_DIR}/${second}.png 0 0)
endforeach()

foreach(pair ${SAME_TEXT})
  string(REPLACE "=" ";" pair ${pair})
  list(GET pair 0 first)
  list(GET pair 1 second)
  file(READ ${WORK_DIR}/${first} first_text)
  file(READ ${WORK_DIR}/${second} second_text)
  if(NOT first_text STREQUAL second_text)
    message(FATAL_ERROR "${WORK_DIR}/${first} and ${WORK_DIR}/${second} differ")
  endif()
endforeach()

execute_process(COMMAND ${VOLREN} render ${WORK_DIR}/saved.json -o ${WORK_DIR}/saved_rerendered.png --quiet
                RESULT_VARIABLE render_result ERROR_VARIABLE render_error)
if(NOT render_result EQUAL 0)
  message(FATAL_ERROR "volren render of the saved scene failed (${render_result}): ${render_error}")
endif()
compare(${WORK_DIR}/last.png ${WORK_DIR}/saved_rerendered.png ${SAVED_MAX_RMSE} ${SAVED_MAX_ABS})
