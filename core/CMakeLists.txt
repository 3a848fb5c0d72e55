# The native core: a static library with everything, and the thin pybind11 module on top of it.
file(GLOB SURFSYNTH_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(surfsynth_core STATIC ${SURFSYNTH_CORE_SOURCES})
target_include_directories(surfsynth_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(surfsynth_core PUBLIC TBB::tbb OpenMeshCore OpenMeshTools PRIVATE Eigen3::Eigen)
target_compile_definitions(surfsynth_core PUBLIC _USE_MATH_DEFINES)

if(SURFSYNTH_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  file(GLOB SURFSYNTH_BIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/*.cpp)
  pybind11_add_module(_core ${SURFSYNTH_BIND_SOURCES})
  target_link_libraries(_core PRIVATE surfsynth_core)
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
endif()
