# Interoperability: files written at test time by other libraries (nibabel, pydicom, GDCM), read by volren and compared with
# what those libraries read back. One setup test writes the files (the fixture); the gtest cases need it.
#
# Debian's python3-nibabel and python3-numpy install for the system interpreter, which a python3 earlier on PATH
# (pyenv, a virtualenv) may not see: /usr/bin/python3 is preferred.
find_program(VOLREN_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(VOLREN_SYSTEM_PYTHON3 NAMES python3)
set(nifti_files ${CMAKE_CURRENT_BINARY_DIR}/nifti_files)

add_executable(nifti_interop_test nifti_interop_test.cpp)
target_link_libraries(nifti_interop_test PRIVATE volren::core volren_warnings nlohmann_json::nlohmann_json GTest::gtest
                                                 GTest::gtest_main)
target_compile_definitions(nifti_interop_test PRIVATE VOLREN_INTEROP_NIFTI_DIR="${nifti_files}")
# Without the files (nibabel missing) each case reports SKIPPED, never passes.
gtest_discover_tests(nifti_interop_test DISCOVERY_TIMEOUT 60 TEST_PREFIX interop.
                     PROPERTIES TIMEOUT 120 LABELS interop FIXTURES_REQUIRED nifti_interop_files
                                SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

if(VOLREN_SYSTEM_PYTHON3)
  # Exit 77: nibabel or numpy is missing; ctest reports the setup skipped and the cases skip (GTEST_SKIP).
  add_test(NAME interop.nifti_files
           COMMAND ${VOLREN_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/make_nifti_files.py ${nifti_files})
  set_tests_properties(interop.nifti_files PROPERTIES FIXTURES_SETUP nifti_interop_files SKIP_RETURN_CODE 77
                                                      LABELS interop TIMEOUT 120)
endif()

# DICOM interoperability: series written at test time by pydicom and GDCM's Python binding (Debian's
# python3-pydicom, python3-gdcm, python3-numpy, importable by the system interpreter), then read by volren. The
# generator is the fixture; without its modules it exits 77 and every case skips (GTEST_SKIP), never passes.
set(interop_dicom_dir ${CMAKE_CURRENT_BINARY_DIR}/dicom)
add_test(NAME interop.dicom_generate
         COMMAND ${VOLREN_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/make_dicom_series.py ${interop_dicom_dir})
set_tests_properties(interop.dicom_generate PROPERTIES LABELS interop TIMEOUT 120 SKIP_RETURN_CODE 77
                                                       FIXTURES_SETUP interop_dicom)
add_executable(dicom_interop_test dicom_interop_test.cpp)
target_link_libraries(dicom_interop_test PRIVATE volren::core volren::cpu volren_warnings nlohmann_json::nlohmann_json
                                                 GTest::gtest GTest::gtest_main)
target_compile_definitions(dicom_interop_test PRIVATE VOLREN_INTEROP_DICOM_DIR="${interop_dicom_dir}")
# One ctest entry for the whole binary: its 27 cases run in under a second together, while starting the binary once per case
# (the VTK, GDCM and TBB libraries it loads) cost 0.7 s each on a loaded 2-core CI machine. gtest's output names
# each failing case. All cases skip together (the fixture's modules), so a skip line means the suite skipped.
add_test(NAME interop.dicom COMMAND dicom_interop_test)
set_tests_properties(interop.dicom PROPERTIES TIMEOUT 60 LABELS interop FIXTURES_REQUIRED interop_dicom
                                              SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# VTI interoperability: files written at test time by VTK's own Python writer (python3-vtk9), a Direction and
# a gradient array before the active Scalars. The generator is the fixture; without vtk it exits 77 and the case
# skips.
set(interop_vtk_dir ${CMAKE_CURRENT_BINARY_DIR}/vtk)
add_test(NAME interop.vtk_files
         COMMAND ${VOLREN_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/make_vtk_files.py ${interop_vtk_dir})
set_tests_properties(interop.vtk_files PROPERTIES LABELS interop TIMEOUT 120 SKIP_RETURN_CODE 77
                                                  FIXTURES_SETUP interop_vtk)
add_executable(vtk_interop_test vtk_interop_test.cpp)
target_link_libraries(vtk_interop_test PRIVATE volren::core volren_warnings nlohmann_json::nlohmann_json
                                               GTest::gtest GTest::gtest_main)
target_compile_definitions(vtk_interop_test PRIVATE VOLREN_INTEROP_VTK_DIR="${interop_vtk_dir}")
add_test(NAME interop.vtk COMMAND vtk_interop_test)
set_tests_properties(interop.vtk PROPERTIES TIMEOUT 60 LABELS interop FIXTURES_REQUIRED interop_vtk
                                            SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
