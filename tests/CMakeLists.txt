find_package(GTest REQUIRED)
file(GLOB SURFSYNTH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cpp)
add_executable(surfsynth_tests ${SURFSYNTH_TEST_SOURCES})
target_link_libraries(surfsynth_tests PRIVATE surfsynth_core GTest::gtest GTest::gtest_main)
target_compile_definitions(surfsynth_tests PRIVATE
  SURFSYNTH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SURFSYNTH_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
if(NOT CMAKE_CROSSCOMPILING)  # a cross-built suite runs whole under its emulator (scripts/package/cross_tests.py)
  include(GoogleTest)
  gtest_discover_tests(surfsynth_tests DISCOVERY_TIMEOUT 60)
endif()
