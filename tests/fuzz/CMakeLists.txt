# The libFuzzer targets, built by the main CMakeLists.txt with -DVOLREN_FUZZ=ON and clang (build_and_run.sh
# configures it into build-fuzz/): each target links the core library itself, instrumented by that option, so
# the fuzz build has no source list of its own to fall behind the library's.
foreach(target raw nrrd metaimage nifti scene vti dicom)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE volren::core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
