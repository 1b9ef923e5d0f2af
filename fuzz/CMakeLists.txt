# libFuzzer target for the scenario reader; clang only (libFuzzer ships with clang).
# Enable from the top-level CMakeLists.txt with add_subdirectory(fuzz), then configure with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja && cmake --build build-fuzz --target fuzz_scenario
#   build-fuzz/fuzz/fuzz_scenario -max_len=4096 -max_total_time=60 fuzz/corpus
# The scenario reader is compiled into the target with coverage and sanitizer
# instrumentation; the rest comes from the library.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_scenario fuzz_scenario.cpp ${CMAKE_SOURCE_DIR}/src/io/scenario.cpp)
  target_compile_options(fuzz_scenario PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_scenario PRIVATE manikin)
endif()
