# `volren view` on the command line: -DCASE=help | missing_scene | bad_scene | bad_script | no_display |
# unsupported_gl | refused_scene
function(expect_one_line_error pattern)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE error TIMEOUT 120)
  if(NOT result EQUAL 1)
    message(FATAL_ERROR "expected exit status 1, got '${result}'; stderr: ${error}")
  endif()
  string(REGEX MATCHALL "\n" newlines "${error}")
  list(LENGTH newlines lines)
  if(NOT lines EQUAL 1 OR NOT error MATCHES "^volren: error: ${pattern}")
    message(FATAL_ERROR "expected one line 'volren: error: ${pattern}...', got: ${error}")
  endif()
endfunction()

# xvfb-run's own authority file, not one in a temporary directory of its own: when that directory cannot be removed
# (seen once while two suites ran at the same time) xvfb-run exits 5 instead of the command's status.
set(xvfb_authority ${CMAKE_CURRENT_BINARY_DIR}/viewer_cli_${CASE}.Xauthority)

if(CASE STREQUAL "help")
  # Every binding of the table in bindings.cpp appears in --help.
  execute_process(COMMAND ${VOLREN} view --help RESULT_VARIABLE result OUTPUT_VARIABLE output)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "volren view --help exited ${result}")
  endif()
  file(READ ${SOURCE} table)
  string(REGEX MATCHALL "\\{\"[^\"]+\", \"[^\"]+\"\\}" entries "${table}")
  list(LENGTH entries count)
  message(STATUS "checking ${count} bindings")
  if(count LESS 15)
    message(FATAL_ERROR "found only ${count} bindings in ${SOURCE}")
  endif()
  foreach(entry ${entries})
    string(REGEX REPLACE "^\\{\"([^\"]+)\", \"([^\"]+)\"\\}$" "\\1" input "${entry}")
    string(FIND "${output}" "${input}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "--help does not list '${input}':\n${output}")
    endif()
  endforeach()
elseif(CASE STREQUAL "missing_scene")
  expect_one_line_error("nope/missing.json: cannot open scene file" ${VOLREN} view nope/missing.json)
elseif(CASE STREQUAL "bad_scene")
  expect_one_line_error(".*bad_scene.json: transfer_function.points.1.value: points must be sorted"
                        ${VOLREN} view ${DATA_DIR}/bad_scene.json)
elseif(CASE STREQUAL "bad_script")
  file(MAKE_DIRECTORY ${WORK_DIR})
  file(WRITE ${WORK_DIR}/script.json "[{\"action\": \"orbit\", \"azimuth\": 5}, {\"action\": \"spin\"}]")
  expect_one_line_error(".*script.json: \\[1\\].action: unknown action 'spin'"
                        ${VOLREN} view ${DATA_DIR}/engine_small.json --script ${WORK_DIR}/script.json)
elseif(CASE STREQUAL "no_display")
  expect_one_line_error("glfw: cannot initialise: "
                        ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY ${VOLREN} view ${DATA_DIR}/engine_small.json)
elseif(CASE STREQUAL "unsupported_gl")
  expect_one_line_error("glfw: cannot open a window with an OpenGL 4.5 core context"
                        ${XVFB_RUN} -a -n ${DISPLAY_NUMBER} -f ${xvfb_authority} ${CMAKE_COMMAND} -E env MESA_GL_VERSION_OVERRIDE=3.3
                        ${VOLREN} view ${DATA_DIR}/engine_small.json)
elseif(CASE STREQUAL "refused_scene")
  # A scene the parser accepts but its volume makes unrenderable (renderer_capabilities.h, once it is loaded), and one
  # the parser refuses for its renderer: each found before the window opens, one line and exit 1.
  expect_one_line_error(".*engine_small.json: sampling.step: 1e-07 voxels would take more than 1e8 samples"
                        ${XVFB_RUN} -a -n ${DISPLAY_NUMBER} -f ${xvfb_authority} ${VOLREN} view ${DATA_DIR}/engine_small.json --set sampling.step=1e-7)
  expect_one_line_error(".*engine_small.json: classification: 'pre' is not available in gl3d"
                        ${XVFB_RUN} -a -n ${DISPLAY_NUMBER} -f ${xvfb_authority} ${VOLREN} view ${DATA_DIR}/engine_small.json --set renderer=gl3d
                        --set classification=pre)
else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()
