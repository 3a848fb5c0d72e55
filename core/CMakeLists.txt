# The native core: a static library with everything, and the thin pybind11 module on top of it.
file(GLOB_RECURSE SURFSYNTH_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(surfsynth_core STATIC ${SURFSYNTH_CORE_SOURCES})
target_include_directories(surfsynth_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(surfsynth_core PUBLIC TBB::tbb OpenMeshCore PRIVATE Eigen3::Eigen)  # no OpenMesh Tools used
target_compile_definitions(surfsynth_core PUBLIC _USE_MATH_DEFINES)

if(SURFSYNTH_BUILD_PYTHON)
  file(GLOB SURFSYNTH_BIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/*.cpp)
  if(SURFSYNTH_PYTHON_INCLUDE_DIR)
    # A cross build (scripts/package/build_wheels.py): the target's CPython headers are given, no
    # interpreter of the target runs here. The module takes Python's symbols from the process that
    # loads it (Linux: left undefined; macOS: looked up at load time), or on Windows from
    # python3XX.dll through the import library SURFSYNTH_PYTHON_LIBRARY.
    set(PYBIND11_NOPYTHON ON)
    find_package(pybind11 2.10 CONFIG REQUIRED)
    if(APPLE)  # a dylib: Zig's Mach-O linker does not link bundles (-bundle); Python loads either
      add_library(_core SHARED ${SURFSYNTH_BIND_SOURCES})
    else()
      add_library(_core MODULE ${SURFSYNTH_BIND_SOURCES})
    endif()
    target_include_directories(_core PRIVATE ${SURFSYNTH_PYTHON_INCLUDE_DIR})
    target_link_libraries(_core PRIVATE pybind11::headers surfsynth_core)
    # The bindings only convert arrays and call the core (built -O3): -Os, as pybind11 advises for
    # binding code, compiles them in far less time.
    target_compile_options(_core PRIVATE -Os)
    set_target_properties(_core PROPERTIES PREFIX "" SUFFIX "${SURFSYNTH_PYTHON_EXTENSION_SUFFIX}"
                                           CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
    if(WIN32)
      target_compile_definitions(_core PRIVATE MS_WIN64)  # PC/pyconfig.h sets it for MSVC only
      target_link_libraries(_core PRIVATE ${SURFSYNTH_PYTHON_LIBRARY})
      target_link_options(_core PRIVATE -static)
    elseif(APPLE)
      # No build path in the dylib's own name: a module is found by its file, never by this name.
      target_link_options(_core PRIVATE -undefined dynamic_lookup
                          -Wl,-install_name,@rpath/_core${SURFSYNTH_PYTHON_EXTENSION_SUFFIX})
    else()
      target_link_options(_core PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/python/linux_exports.map)
    endif()
  else()
    set(PYBIND11_FINDPYTHON ON)
    find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
    find_package(pybind11 2.10 CONFIG REQUIRED)
    pybind11_add_module(_core ${SURFSYNTH_BIND_SOURCES})
    target_link_libraries(_core PRIVATE surfsynth_core)
  endif()
  target_compile_definitions(_core PRIVATE SURFSYNTH_VERSION="${PROJECT_VERSION}")
  # The importable package lives in build/python/surfsynth: the pure-Python files plus _core.
  set(SURFSYNTH_PY_OUT ${PROJECT_BINARY_DIR}/python/surfsynth)
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SURFSYNTH_PY_OUT})
  file(GLOB SURFSYNTH_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/surfsynth/*.py)
  add_custom_target(surfsynth_python ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SURFSYNTH_PY_OUT}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${SURFSYNTH_PY_SOURCES} ${SURFSYNTH_PY_OUT}
    DEPENDS ${SURFSYNTH_PY_SOURCES}
    COMMENT "Copying the surfsynth Python package")
  add_dependencies(_core surfsynth_python)
  # What a wheel holds (pyproject.toml: scikit-build-core installs into the wheel's surfsynth/).
  install(TARGETS _core LIBRARY DESTINATION surfsynth RUNTIME DESTINATION surfsynth)
  install(FILES ${SURFSYNTH_PY_SOURCES} DESTINATION surfsynth)
endif()
