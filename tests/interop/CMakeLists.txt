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

# A suite whose generator (a Python script writing files with another library) is its ctest fixture, and whose
# gtest binary runs as one ctest entry: its cases run in under a second together, while starting the binary once
# per case (the VTK, GDCM and TBB libraries it loads) cost 0.7 s each on a loaded 2-core CI machine; gtest's output
# names each failing case. Without the generator's modules it exits 77 and every case skips (GTEST_SKIP), never
# passes. The binary gets the files' folder as VOLREN_INTEROP_<NAME>_DIR.
function(volren_interop_suite name setup_name generator)
  string(TOUPPER ${name} upper)
  set(files ${CMAKE_CURRENT_BINARY_DIR}/${name})
  add_test(NAME interop.${setup_name} COMMAND ${VOLREN_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/${generator} ${files})
  set_tests_properties(interop.${setup_name} PROPERTIES LABELS interop TIMEOUT 120 SKIP_RETURN_CODE 77
                                                       FIXTURES_SETUP interop_${name})
  add_executable(${name}_interop_test ${name}_interop_test.cpp)
  target_link_libraries(${name}_interop_test PRIVATE volren::core volren::cpu volren_warnings
                                                     nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name}_interop_test PRIVATE VOLREN_INTEROP_${upper}_DIR="${files}")
  add_test(NAME interop.${name} COMMAND ${name}_interop_test)
  set_tests_properties(interop.${name} PROPERTIES TIMEOUT 60 LABELS interop FIXTURES_REQUIRED interop_${name}
                                                  SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

# DICOM: series written by pydicom and GDCM's Python binding (python3-pydicom, python3-gdcm, python3-numpy), and
# the same anatomy as NIfTI by nibabel.
volren_interop_suite(dicom dicom_generate make_dicom_series.py)
# VTI: files written by VTK's own Python writer (python3-vtk9), a Direction and a gradient array before the
# active Scalars.
volren_interop_suite(vtk vtk_files make_vtk_files.py)
