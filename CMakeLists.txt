cmake_minimum_required(VERSION 3.20)
project(surfsynth VERSION 0.1.0 LANGUAGES CXX)

option(SURFSYNTH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SURFSYNTH_BUILD_PYTHON "Build the pybind11 module surfsynth._core" ON)
option(SURFSYNTH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SURFSYNTH_FUZZ "Build the libFuzzer harnesses in tests/fuzz (needs clang; ASan + UBSan)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra)
# Floating-point results the same on every platform: no fused multiply-add contraction (clang's
# default contracts within an expression where the target has FMA, as arm64 has).
add_compile_options(-ffp-contract=off)
if(SURFSYNTH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -Wno-maybe-uninitialized)  # GCC's false positives in OpenMesh headers under ASan
  add_link_options(-fsanitize=address,undefined)
endif()
if(SURFSYNTH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SURFSYNTH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-16")
  endif()
  # Coverage instrumentation everywhere; only the harnesses link libFuzzer's main (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)  # a static TBB (the cross builds) links it
find_package(TBB 2021 CONFIG REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)  # no version file in Debian's package
find_package(Eigen3 3.3 CONFIG REQUIRED)  # PCA of the search index (a dependency of libopenmesh-dev)

add_subdirectory(core)

if(SURFSYNTH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SURFSYNTH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
