cmake_minimum_required(VERSION 3.25)
# C is enabled as well as C++: Debian's patched FindHDF5, pulled in by VTK, runs a C try_compile.
project(volren VERSION 0.1.0 LANGUAGES C CXX)

option(VOLREN_BUILD_TESTS "Build the test suite" ON)
option(VOLREN_WITH_GL "Build the OpenGL backend (OSMesa and EGL headless contexts)" ON)
option(VOLREN_BUILD_BENCH "Build the benchmark programs in bench/ (the VTK peer)" ON)
option(VOLREN_STD_THREADS "Spread work with std::thread instead of oneTBB (for ThreadSanitizer builds)" OFF)
# The libFuzzer build (tests/fuzz/build_and_run.sh, clang): the core library, instrumented, and the fuzz targets
# linked against it, from the same source list as every other build; nothing else.
option(VOLREN_FUZZ "Build only the core library (instrumented) and the libFuzzer targets of tests/fuzz (clang)" OFF)
if(VOLREN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VOLREN_FUZZ needs clang (libFuzzer): CC=clang-14 CXX=clang++-14 cmake -DVOLREN_FUZZ=ON ...")
  endif()
  set(VOLREN_BUILD_TESTS OFF)
  set(VOLREN_WITH_GL OFF)
  set(VOLREN_BUILD_BENCH OFF)
  # Coverage and both sanitizers everywhere the library's code runs; every report is fatal (UBSan would
  # otherwise print and carry on), so libFuzzer stops and keeps the input.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
# Installed binaries find the installed libraries next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# Warnings live on an INTERFACE target instead of global flags.
add_library(volren_warnings INTERFACE)
target_compile_options(volren_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(hwy 1.0 REQUIRED)  # Google Highway: the CPU packet kernel's SIMD, dispatched at run time
find_package(nlohmann_json REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake config for it names /usr/include/opencv4 even without OpenCV.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(ZLIB REQUIRED)
set(volren_vtk_components IOImage IOXML CommonCore CommonDataModel)
if(VOLREN_BUILD_BENCH)
  # The benchmark's VTK peer renders with VTK; asked for here, at the top, so that VTK's config also finds the
  # rendering modules' own dependencies (X11, GLEW) in the scope its imported targets live in.
  list(APPEND volren_vtk_components RenderingCore RenderingOpenGL2 RenderingVolume RenderingVolumeOpenGL2)
endif()
find_package(VTK 9.1 REQUIRED COMPONENTS ${volren_vtk_components})
# DICOM through GDCM (Debian's libgdcm-dev): its codecs decode every common transfer syntax.
find_package(GDCM 3.0 REQUIRED)

add_subdirectory(src/core)
if(VOLREN_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(src/cpu)
if(VOLREN_WITH_GL)
  add_subdirectory(src/gl)
endif()
add_subdirectory(src/renderers)
if(VOLREN_WITH_GL)
  add_subdirectory(src/viewer)
endif()
add_subdirectory(src/cli)
if(VOLREN_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(VOLREN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(CMakePackageConfigHelpers)
# Each layer installs its own public headers (src/*/CMakeLists.txt): the GL ones only when GL is built.
install(EXPORT volrenTargets NAMESPACE volren:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/volren)
configure_package_config_file(src/volrenConfig.cmake.in ${PROJECT_BINARY_DIR}/volrenConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/volren)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/volrenConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/volrenConfig.cmake ${PROJECT_BINARY_DIR}/volrenConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/volren)
