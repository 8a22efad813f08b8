# The libFuzzer build: standalone, never part of the main build (which stays gcc-only). build_and_run.sh
# configures it into build-fuzz/ with CC=clang-14 CXX=clang++-14:
#   cmake -S tests/fuzz -B build-fuzz -G Ninja
# The core library's sources are compiled here directly with -fsanitize=fuzzer-no-link,address,undefined and
# each target is linked with -fsanitize=fuzzer,address,undefined. VTK, OpenImageIO, TBB and zlib are the
# system's (uninstrumented) libraries, found as the main CMakeLists.txt and src/core/CMakeLists.txt find them.
cmake_minimum_required(VERSION 3.25)
# C is enabled as well as C++: Debian's patched FindHDF5, pulled in by VTK, runs a C try_compile.
project(volren_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz build needs clang (libFuzzer): CC=clang-14 CXX=clang++-14 cmake -S tests/fuzz ...")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

get_filename_component(VOLREN_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake config for it names /usr/include/opencv4 even without OpenCV.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(ZLIB REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS IOImage IOXML CommonCore CommonDataModel)

# Every report is fatal (UBSan would otherwise print and carry on), so libFuzzer stops and saves the input.
set(VOLREN_SANITIZE address,undefined)
set(VOLREN_SANITIZE_FLAGS -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

set(core ${VOLREN_ROOT}/src/core)
add_library(volren_core_fuzz STATIC
  ${core}/volume.cpp
  ${core}/volume_io.cpp
  ${core}/io_common.cpp
  ${core}/io_raw.cpp
  ${core}/io_nrrd.cpp
  ${core}/io_metaimage.cpp
  ${core}/io_vtk.cpp
  ${core}/io_nifti.cpp
  ${core}/generators.cpp
  ${core}/gradient.cpp
  ${core}/transfer_function.cpp
  ${core}/classification_table.cpp
  ${core}/transfer_function_2d.cpp
  ${core}/preintegration_table.cpp
  ${core}/ray.cpp
  ${core}/camera.cpp
  ${core}/image.cpp
  ${core}/scene.cpp
  ${core}/scene_json.cpp)
target_include_directories(volren_core_fuzz PUBLIC ${VOLREN_ROOT}/include)
target_compile_options(volren_core_fuzz PUBLIC -fsanitize=fuzzer-no-link,${VOLREN_SANITIZE} ${VOLREN_SANITIZE_FLAGS})
target_link_libraries(volren_core_fuzz
  PUBLIC glm::glm
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::OpenImageIO ZLIB::ZLIB TBB::tbb
          VTK::IOImage VTK::IOXML VTK::CommonCore VTK::CommonDataModel)

foreach(target raw nrrd metaimage nifti scene)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE volren_core_fuzz)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,${VOLREN_SANITIZE})
endforeach()
