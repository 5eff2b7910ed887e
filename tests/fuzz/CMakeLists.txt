# libFuzzer targets (clang only): configure with -DPLUSHIE_BUILD_FUZZERS=ON and CMAKE_CXX_COMPILER=clang++.
# The libraries are then built with -fsanitize=fuzzer-no-link,address,undefined (see the top level).
foreach(target fuzz_design fuzz_create fuzz_print)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE plushie_ops plushie_print plushie_mesher)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
