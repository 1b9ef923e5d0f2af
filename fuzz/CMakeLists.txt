# The readers' libFuzzer targets; clang only (libFuzzer ships with clang). `make fuzz` builds
# them in the sanitizer build (build-asan) and runs them all (scripts/fuzz.sh).
# By hand: make asan-configure, cmake --build build-asan --target fuzz_scenario, then
#   build-asan/fuzz/fuzz_scenario -max_len=4096 -max_total_time=60 CORPUS fuzz/corpus/scenario
# Each reader is compiled into its target with coverage and sanitizer instrumentation; the
# rest comes from the library (itself built with the sanitizers in build-asan).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_scenario fuzz_scenario.cpp ${CMAKE_SOURCE_DIR}/src/io/scenario.cpp)
  target_compile_options(fuzz_scenario PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_scenario PRIVATE manikin)
  # The C3D reader, the same way (seed it with real C3D files: fuzz_c3d.cpp).
  add_executable(fuzz_c3d fuzz_c3d.cpp ${CMAKE_SOURCE_DIR}/src/mocap/c3d.cpp)
  target_compile_options(fuzz_c3d PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_c3d PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_c3d PRIVATE manikin)
  # The text motion-capture readers (TRC, BVH): the first byte picks the reader.
  #   build-asan/fuzz/fuzz_mocap_text -max_len=8192 -max_total_time=180 CORPUS
  add_executable(fuzz_mocap_text fuzz_mocap_text.cpp ${CMAKE_SOURCE_DIR}/src/mocap/trc.cpp ${CMAKE_SOURCE_DIR}/src/mocap/bvh.cpp)
  target_compile_options(fuzz_mocap_text PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_mocap_text PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_mocap_text PRIVATE manikin)
  # The live stream's datagram decoder (JSON and binary), with the encoders' round trip:
  #   build-asan/fuzz/fuzz_mocap_datagram -max_len=4096 -max_total_time=180 CORPUS
  add_executable(fuzz_mocap_datagram fuzz_mocap_datagram.cpp ${CMAKE_SOURCE_DIR}/src/mocap/stream.cpp)
  target_compile_options(fuzz_mocap_datagram PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_mocap_datagram PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_mocap_datagram PRIVATE manikin_mocap Boost::headers nlohmann_json::nlohmann_json)
  # The marker mapping reader (seed it with the shipped mappings: manikin mapping NAME > f.yaml):
  #   build-asan/fuzz/fuzz_mapping -max_len=4096 -max_total_time=180 CORPUS
  add_executable(fuzz_mapping fuzz_mapping.cpp ${CMAKE_SOURCE_DIR}/src/io/mocap_mapping.cpp)
  target_compile_options(fuzz_mapping PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_mapping PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_mapping PRIVATE manikin)
  # The design study reader and the scenario value paths (seed it with examples/studies/*.yaml):
  #   build-asan/fuzz/fuzz_study -max_len=4096 -max_total_time=180 CORPUS
  add_executable(fuzz_study fuzz_study.cpp ${CMAKE_SOURCE_DIR}/src/io/study_file.cpp ${CMAKE_SOURCE_DIR}/src/io/scenario_edit.cpp)
  target_compile_options(fuzz_study PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_study PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_definitions(fuzz_study PRIVATE MANIKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(fuzz_study PRIVATE manikin)
  # Mesh files through the size guards and Assimp (the first byte picks the format):
  #   build-asan/fuzz/fuzz_mesh -max_len=65536 -timeout=10 CORPUS fuzz/corpus/mesh
  # The Assimp reader (src/scene/assimp/reader.cpp, elsewhere the module manikin-mesh-reader.so)
  # is compiled in too, so that its checks are instrumented; load_mesh_file calls it directly.
  add_executable(fuzz_mesh fuzz_mesh.cpp ${CMAKE_SOURCE_DIR}/src/scene/mesh_file.cpp ${CMAKE_SOURCE_DIR}/src/scene/mesh_guard.cpp
                 ${CMAKE_SOURCE_DIR}/src/scene/assimp/reader.cpp)
  target_compile_options(fuzz_mesh PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_mesh PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_mesh PRIVATE manikin assimp::assimp)
  # The studio's messages to a session (server.cpp's WebSocket commands):
  #   build-asan/fuzz/fuzz_studio -max_len=2048 CORPUS fuzz/corpus/studio
  add_executable(fuzz_studio fuzz_studio.cpp ${CMAKE_SOURCE_DIR}/src/studio/session.cpp)
  target_compile_options(fuzz_studio PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_studio PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_definitions(fuzz_studio PRIVATE MANIKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(fuzz_studio PRIVATE manikin)
  # An ANSUR II CSV (the first byte picks the sex):
  #   build-asan/fuzz/fuzz_ansur -max_len=8192 CORPUS fuzz/corpus/ansur
  add_executable(fuzz_ansur fuzz_ansur.cpp ${CMAKE_SOURCE_DIR}/src/body/anthropometry.cpp)
  target_compile_options(fuzz_ansur PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_ansur PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_ansur PRIVATE manikin)
  # OpenSim's motion files (.mot) and URDF robots (seeds: fuzz/corpus/mot, fuzz/corpus/urdf):
  #   build-asan/fuzz/fuzz_opensim -max_len=8192 CORPUS fuzz/corpus/mot
  add_executable(fuzz_opensim fuzz_opensim.cpp ${CMAKE_SOURCE_DIR}/src/io/opensim.cpp)
  target_compile_options(fuzz_opensim PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_opensim PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_opensim PRIVATE manikin)
  add_executable(fuzz_urdf fuzz_urdf.cpp ${CMAKE_SOURCE_DIR}/src/io/urdf.cpp)
  target_compile_options(fuzz_urdf PRIVATE -fsanitize=fuzzer,address,undefined -g -O1 ${MANIKIN_WARNINGS})
  target_link_options(fuzz_urdf PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(fuzz_urdf SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${CMAKE_SOURCE_DIR}/src/io)
  target_link_libraries(fuzz_urdf PRIVATE manikin yaml-cpp ${urdfdom_LIBRARIES} PkgConfig::TINYXML)
  set(MANIKIN_FUZZERS fuzz_scenario fuzz_study fuzz_mapping fuzz_mesh fuzz_c3d fuzz_mocap_text fuzz_mocap_datagram
      fuzz_studio fuzz_ansur fuzz_opensim fuzz_urdf PARENT_SCOPE)
endif()
