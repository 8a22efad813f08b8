# Interoperability: files written at test time by other libraries (nibabel here), read by volren and compared with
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
