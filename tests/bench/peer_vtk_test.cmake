# The benchmark's VTK peer renders what volren renders: the same scene through volren_peer_vtk (under xvfb-run)
# and through volren must agree, or the race in docs/vtk-race.md would compare different pictures.
#   -DVOLREN=... -DPEER=... -DCOMPARE=... -DXVFB_RUN=... -DSCENE=... -DMAPPER=fixed|gpu -DSETS="a;b" -DWORK_DIR=...
#   -DMAX_RMSE=... -DMAX_ABS=...
file(MAKE_DIRECTORY ${WORK_DIR})
set(overrides)
foreach(set ${SETS})
  list(APPEND overrides --set ${set})
endforeach()
execute_process(COMMAND ${VOLREN} render ${SCENE} -o ${WORK_DIR}/volren.exr --quiet ${overrides}
                RESULT_VARIABLE result ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "volren render failed: ${err}")
endif()
execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 640x480x24" ${PEER} ${SCENE} -o ${WORK_DIR}/peer.exr
                        --mapper ${MAPPER} --repeat 1 ${overrides}
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 240)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "volren_peer_vtk failed (${result}): ${err}")
endif()
message(STATUS "${out}")
execute_process(COMMAND ${COMPARE} --reference ${WORK_DIR}/volren.exr --actual ${WORK_DIR}/peer.exr
                        --diff ${WORK_DIR}/diff.png --max-rmse ${MAX_RMSE} --max-abs ${MAX_ABS}
                        --pixel-threshold 1 --max-fail-fraction 1
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${out}${err}")
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the VTK peer's image differs from volren's beyond RMSE ${MAX_RMSE} / max ${MAX_ABS} "
                      "(diff: ${WORK_DIR}/diff.png)")
endif()
