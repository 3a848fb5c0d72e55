# CMake toolchain for the cross builds: Zig's clang (`zig cc`, from the ziglang package on PyPI) for one
# target. scripts/package/build_wheels.py writes the wrappers (cc, c++, ar, ranlib, rc, each calling
# zig with the target baked in) into SURFSYNTH_ZIG_BIN and passes it with SURFSYNTH_ZIG_TARGET, e.g.
#   -DCMAKE_TOOLCHAIN_FILE=zig_toolchain.cmake -DSURFSYNTH_ZIG_BIN=... -DSURFSYNTH_ZIG_TARGET=x86_64-windows-gnu
set(CMAKE_TRY_COMPILE_PLATFORM_VARIABLES SURFSYNTH_ZIG_BIN SURFSYNTH_ZIG_TARGET)
if(NOT SURFSYNTH_ZIG_BIN OR NOT SURFSYNTH_ZIG_TARGET)
  message(FATAL_ERROR "zig_toolchain.cmake needs -DSURFSYNTH_ZIG_BIN=<wrappers> -DSURFSYNTH_ZIG_TARGET=<zig target>")
endif()

string(REGEX MATCH "^[^-]+" _arch "${SURFSYNTH_ZIG_TARGET}")
if(SURFSYNTH_ZIG_TARGET MATCHES "-windows")
  set(CMAKE_SYSTEM_NAME Windows)
elseif(SURFSYNTH_ZIG_TARGET MATCHES "-macos")
  set(CMAKE_SYSTEM_NAME Darwin)
  set(CMAKE_OSX_SYSROOT "" CACHE PATH "zig carries the macOS SDK stubs itself" FORCE)
  string(REGEX MATCH "macos\\.([0-9.]+)" _ "${SURFSYNTH_ZIG_TARGET}")
  set(CMAKE_OSX_DEPLOYMENT_TARGET "${CMAKE_MATCH_1}" CACHE STRING "" FORCE)
  if(_arch STREQUAL "aarch64")
    set(CMAKE_OSX_ARCHITECTURES arm64 CACHE STRING "" FORCE)
  else()
    set(CMAKE_OSX_ARCHITECTURES x86_64 CACHE STRING "" FORCE)
  endif()
else()
  set(CMAKE_SYSTEM_NAME Linux)
endif()
set(CMAKE_SYSTEM_PROCESSOR ${_arch})

set(CMAKE_C_COMPILER ${SURFSYNTH_ZIG_BIN}/cc)
set(CMAKE_CXX_COMPILER ${SURFSYNTH_ZIG_BIN}/c++)
set(CMAKE_AR ${SURFSYNTH_ZIG_BIN}/ar CACHE FILEPATH "" FORCE)
set(CMAKE_RANLIB ${SURFSYNTH_ZIG_BIN}/ranlib CACHE FILEPATH "" FORCE)
set(CMAKE_RC_COMPILER ${SURFSYNTH_ZIG_BIN}/rc CACHE FILEPATH "" FORCE)

# Libraries and headers of the target only (the deps prefix), programs from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
