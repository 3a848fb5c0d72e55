# libFuzzer harnesses (SURFSYNTH_FUZZ=ON, clang): run them with scripts/fuzz.sh [seconds].
foreach(name fuzz_mesh fuzz_image)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE surfsynth_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
