cmake_minimum_required(VERSION 3.20)
project(manikin VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The Python module (python/) links the layers' static libraries into a shared object, so every
# layer is compiled as position-independent code (no measurable cost on x86-64).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MANIKIN_BUILD_TESTS "Build the unit and integration tests" ON)
option(MANIKIN_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)          # gives OMPL_INCLUDE_DIRS / OMPL_LIBRARIES, no target
find_package(Boost REQUIRED COMPONENTS filesystem system)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp 5 REQUIRED)
# Open CASCADE (Debian's libocct-*-dev 7.6): STEP and IGES scenes through XDE, behind
# src/scene/cad_file.cpp only (cad_file.hpp); OpenCASCADE_INCLUDE_DIR, one target per toolkit.
find_package(OpenCASCADE REQUIRED)
set(MANIKIN_OCCT_LIBS TKXDESTEP TKXDEIGES TKSTEP TKIGES TKXSBase TKXCAF TKCAF TKLCAF TKBRep TKMesh
    TKTopAlgo TKG3d TKMath TKernel)
find_package(mujoco 2.2 REQUIRED)   # target mujoco::mujoco; only src/physics/physics.cpp includes it
# Debian's libmujoco-dev 2.2.2 lists /usr/include/libqhull_r/ among the target's include
# folders without depending on the package that has it; MuJoCo's headers never include qhull,
# so folders that do not exist are dropped.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing)
foreach(dir IN LISTS _mujoco_includes)
  if(EXISTS "${dir}")
    list(APPEND _mujoco_existing "${dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
find_package(embree 3 REQUIRED)      # Debian libembree-dev 3.13: imported target `embree`
find_package(Threads REQUIRED)

set(MANIKIN_WARNINGS -Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 at -O3 reports false -Wrestrict warnings inside libstdc++ for "literal" + std::string
  # (GCC bug 105329); every other warning stays on.
  list(APPEND MANIKIN_WARNINGS -Wno-restrict)
endif()

find_package(SQLite3 REQUIRED)      # the design studies' results (studies layer)
find_package(TBB REQUIRED)          # oneTBB: parallel members and strategies (study layer)
find_package(pagmo REQUIRED)        # NSGA-II for the design studies (studies layer): target Pagmo::pagmo

option(MANIKIN_TSAN "Build with ThreadSanitizer (make tsan)" OFF)
if(MANIKIN_TSAN)
  # -Wno-tsan: GCC warns that ThreadSanitizer does not model the
  # atomic_thread_fence in boost.asio's std_fenced_block (system headers the
  # studio server includes); the race check itself is unaffected, and the
  # tests that run under it report nothing.
  add_compile_options(-fsanitize=thread -g -Wno-tsan)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(MANIKIN_TSAN)
endif()

option(MANIKIN_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer (make asan)" OFF)
if(MANIKIN_ASAN)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(MANIKIN_ASAN)
endif()

# The library: one static library per layer (docs/ARCHITECTURE.md), each linking only the
# layers below it and, PRIVATE, the third-party library it hides (FCL behind collision, OMPL
# behind plan, MuJoCo behind physics, Embree behind ergo, TBB behind study, yaml-cpp behind io).
# Which headers a layer's sources may include is checked by scripts/check-layers.py (a test).
add_library(manikin_core INTERFACE)
target_include_directories(manikin_core INTERFACE ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(manikin_core INTERFACE Eigen3::Eigen Threads::Threads)

# manikin_layer(NAME FOLDER PUBLIC_DEPS... [PRIVATE private_deps...])
function(manikin_layer name folder)
  cmake_parse_arguments(L "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(${name} STATIC ${sources})
  target_compile_options(${name} PRIVATE ${MANIKIN_WARNINGS})
  target_link_libraries(${name} PUBLIC manikin_core ${L_PUBLIC})
  if(L_PRIVATE)
    target_link_libraries(${name} PRIVATE ${L_PRIVATE})
  endif()
endfunction()

manikin_layer(manikin_kinematics kinematics)
manikin_layer(manikin_body body PUBLIC manikin_kinematics)
# Motion capture: files (C3D, TRC, BVH) read by hand, no packaged library (mocap.hpp); the
# retargeting onto a member (retarget.hpp); the live stream over UDP (Boost.Asio, header-only).
manikin_layer(manikin_mocap mocap PUBLIC manikin_body PRIVATE Boost::headers nlohmann_json::nlohmann_json)
manikin_layer(manikin_scene scene)
# Assimp only in the mesh reader's module (src/scene/assimp/reader.cpp), which load_mesh_file
# loads on the first mesh file (src/scene/mesh_reader.hpp says why): found beside the program or
# library that reads (bin/, the Python package), or here.
add_library(manikin_mesh_reader MODULE ${CMAKE_SOURCE_DIR}/src/scene/assimp/reader.cpp)
set_target_properties(manikin_mesh_reader PROPERTIES OUTPUT_NAME manikin-mesh-reader PREFIX "" SUFFIX ".so"
                                                     LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_compile_options(manikin_mesh_reader PRIVATE ${MANIKIN_WARNINGS})
target_link_libraries(manikin_mesh_reader PRIVATE assimp::assimp)
add_dependencies(manikin_scene manikin_mesh_reader)
# Open CASCADE only in the CAD reader's own executable (src/scene/occt/cad_reader.cpp), which
# load_cad_file starts for each STEP or IGES file: found beside the program or library that
# reads (bin/, the Python package), or here.
add_executable(manikin_cad_reader ${CMAKE_SOURCE_DIR}/src/scene/occt/cad_reader.cpp)
set_target_properties(manikin_cad_reader PROPERTIES OUTPUT_NAME manikin-cad-reader
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_compile_options(manikin_cad_reader PRIVATE ${MANIKIN_WARNINGS})
target_link_libraries(manikin_cad_reader PRIVATE manikin_scene ${MANIKIN_OCCT_LIBS})
target_include_directories(manikin_cad_reader SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
target_compile_definitions(manikin_scene PRIVATE MANIKIN_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
manikin_layer(manikin_collision collision PUBLIC manikin_body manikin_scene PRIVATE fcl)
manikin_layer(manikin_plan plan PUBLIC manikin_collision manikin_mocap PRIVATE ${OMPL_LIBRARIES} Boost::filesystem Boost::system)
target_include_directories(manikin_plan SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
manikin_layer(manikin_physics physics PUBLIC manikin_plan PRIVATE mujoco::mujoco)
manikin_layer(manikin_ergo ergo PUBLIC manikin_plan PRIVATE embree)
manikin_layer(manikin_render render PUBLIC manikin_plan)
manikin_layer(manikin_study study PUBLIC manikin_render PRIVATE TBB::tbb)
manikin_layer(manikin_evaluate evaluate PUBLIC manikin_study manikin_physics manikin_ergo nlohmann_json::nlohmann_json)
# URDF robots through urdfdom (its TinyXML for the elements' lines); both from Debian.
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
manikin_layer(manikin_io io PUBLIC manikin_evaluate nlohmann_json::nlohmann_json PRIVATE yaml-cpp ${urdfdom_LIBRARIES} PkgConfig::TINYXML)
target_include_directories(manikin_io SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
# The studio's server: Boost.Beast (header-only) for HTTP and the WebSocket (docs/studio.md).
manikin_layer(manikin_studio studio PUBLIC manikin_io PRIVATE Boost::headers)

# Design studies: members x design points in parallel into an SQLite database (docs/study.md).
manikin_layer(manikin_studies studies PUBLIC manikin_io PRIVATE SQLite::SQLite3)
# NSGA-II through pagmo, in a library of its own (src/studies/optimise/): pagmo copies its
# benchmark problems' tables when it is loaded, some 50 ms at every start of a program that
# links it, so the CLI leaves `study --optimise` to the program manikin-optimise (below).
add_library(manikin_optimise STATIC ${CMAKE_SOURCE_DIR}/src/studies/optimise/study_optimise.cpp)
target_compile_options(manikin_optimise PRIVATE ${MANIKIN_WARNINGS})
target_link_libraries(manikin_optimise PUBLIC manikin_studies PRIVATE Pagmo::pagmo)

# Everything, for the tests, benchmarks, tools and the Python module.
add_library(manikin INTERFACE)
target_link_libraries(manikin INTERFACE manikin_studio manikin_studies manikin_optimise)

# The studio's page (web/): three.js bundled by esbuild into build/web, which the binary
# serves. npm ci (make deps) puts the pinned packages of web/package-lock.json in web/node_modules.
set(MANIKIN_WEB_OUT ${CMAKE_BINARY_DIR}/web)
find_program(NODE_EXECUTABLE node)
file(GLOB MANIKIN_WEB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/web/src/*.js)
if(NODE_EXECUTABLE AND EXISTS ${CMAKE_SOURCE_DIR}/web/node_modules/esbuild AND EXISTS ${CMAKE_SOURCE_DIR}/web/build.mjs)
  add_custom_command(
    OUTPUT ${MANIKIN_WEB_OUT}/app.js ${MANIKIN_WEB_OUT}/index.html
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_SOURCE_DIR}/web/build.mjs ${MANIKIN_WEB_OUT}
    DEPENDS ${MANIKIN_WEB_SOURCES} ${CMAKE_SOURCE_DIR}/web/index.html ${CMAKE_SOURCE_DIR}/web/app.css
            ${CMAKE_SOURCE_DIR}/web/build.mjs ${CMAKE_SOURCE_DIR}/web/package-lock.json
    COMMENT "Bundling the studio's page (esbuild)")
  add_custom_target(studio_web ALL DEPENDS ${MANIKIN_WEB_OUT}/app.js)
else()
  message(WARNING "The studio's page is not built: node or web/node_modules is missing (make deps runs npm ci in web/)")
endif()

if(NOT EXISTS ${CMAKE_SOURCE_DIR}/apps/manikin/main.cpp)
  message(FATAL_ERROR "apps/manikin/main.cpp is missing")
endif()
# One file per group of subcommands (commands.hpp); main.cpp holds the rest. Two programs from
# them: manikin, and manikin-optimise, the same with NSGA-II linked (cmd_study.cpp is built
# for each; `manikin study --optimise` runs manikin-optimise, so that pagmo is loaded only
# there).
file(GLOB MANIKIN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/manikin/*.cpp)
list(REMOVE_ITEM MANIKIN_CLI_SOURCES ${CMAKE_SOURCE_DIR}/apps/manikin/cmd_study.cpp)
add_library(manikin_cli_common OBJECT ${MANIKIN_CLI_SOURCES})
add_executable(manikin_cli ${CMAKE_SOURCE_DIR}/apps/manikin/cmd_study.cpp)
add_executable(manikin_optimise_cli ${CMAKE_SOURCE_DIR}/apps/manikin/cmd_study.cpp)
set_target_properties(manikin_cli PROPERTIES OUTPUT_NAME manikin RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set_target_properties(manikin_optimise_cli PROPERTIES OUTPUT_NAME manikin-optimise RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(manikin_optimise_cli PRIVATE manikin_optimise)
target_compile_definitions(manikin_optimise_cli PRIVATE MANIKIN_OPTIMISE=1)
add_dependencies(manikin_cli manikin_cad_reader manikin_optimise_cli)
# MPI (Open MPI from Debian): `mpirun -n N manikin study FILE` shares a study across ranks
# (apps/manikin/study_mpi.cpp) through the module manikin-mpi.so beside the programs, which
# only that loads (apps/manikin/mpi_transport.hpp says why). Without it a study runs threaded
# on one machine.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(manikin_mpi MODULE ${CMAKE_SOURCE_DIR}/apps/manikin/mpi/transport.cpp)
  set_target_properties(manikin_mpi PROPERTIES OUTPUT_NAME manikin-mpi PREFIX "" SUFFIX ".so"
                                               LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_compile_options(manikin_mpi PRIVATE ${MANIKIN_WARNINGS})
  target_link_libraries(manikin_mpi PRIVATE MPI::MPI_CXX)
  add_dependencies(manikin_cli manikin_mpi)
  add_dependencies(manikin_optimise_cli manikin_mpi)
endif()
foreach(t manikin_cli_common manikin_cli manikin_optimise_cli)
  target_compile_options(${t} PRIVATE ${MANIKIN_WARNINGS})
  target_link_libraries(${t} PRIVATE manikin_studio manikin_studies CLI11::CLI11)
  target_compile_definitions(${t} PRIVATE MANIKIN_VERSION="${PROJECT_VERSION}" MANIKIN_STUDIO_ASSETS="${MANIKIN_WEB_OUT}")
  if(TARGET studio_web)
    add_dependencies(${t} studio_web)
  endif()
endforeach()
target_link_libraries(manikin_cli PRIVATE manikin_cli_common)
target_link_libraries(manikin_optimise_cli PRIVATE manikin_cli_common)
# The programs' allocator: jemalloc with transparent huge pages (apps/manikin/allocator.cpp
# says why). Not under the sanitizers, which bring their own.
if(NOT MANIKIN_TSAN AND NOT MANIKIN_ASAN)
  pkg_check_modules(JEMALLOC IMPORTED_TARGET jemalloc)
endif()
if(JEMALLOC_FOUND)
  target_compile_definitions(manikin_cli_common PRIVATE MANIKIN_HAVE_JEMALLOC=1)
  target_link_libraries(manikin_cli PRIVATE PkgConfig::JEMALLOC)
  target_link_libraries(manikin_optimise_cli PRIVATE PkgConfig::JEMALLOC)
elseif(NOT MANIKIN_TSAN AND NOT MANIKIN_ASAN)
  message(WARNING "jemalloc not found: the manikin programs use glibc's malloc (make deps installs libjemalloc-dev)")
endif()
if(MPI_CXX_FOUND)
  set(MANIKIN_MPIEXEC "${MPIEXEC_EXECUTABLE}")
else()
  message(WARNING "MPI not found: manikin study runs on one machine only (make deps installs libopenmpi-dev)")
  set(MANIKIN_MPIEXEC "")
endif()

# Programs that regenerate the tables of docs/ (tools/gen_*.cpp, e.g. gen_validation).
file(GLOB MANIKIN_TOOLS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/gen_*.cpp)
foreach(src ${MANIKIN_TOOLS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${MANIKIN_WARNINGS})
  target_link_libraries(${name} PRIVATE manikin)
  target_compile_definitions(${name} PRIVATE MANIKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
# examples/cad/housing.step is written with Open CASCADE itself.
if(TARGET gen_cad_example)
  target_link_libraries(gen_cad_example PRIVATE ${MANIKIN_OCCT_LIBS} TKPrim TKBO TKBool)
  target_include_directories(gen_cad_example SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
endif()

# The scenario reader's libFuzzer target (clang only; see fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

if(MANIKIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # one test program per tests/test_*.cpp
  file(GLOB MANIKIN_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
  foreach(src ${MANIKIN_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${MANIKIN_WARNINGS})
    target_compile_definitions(${name} PRIVATE
      MANIKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      MANIKIN_CLI="$<TARGET_FILE:manikin_cli>"
      MANIKIN_MPIEXEC="${MANIKIN_MPIEXEC}")
    target_link_libraries(${name} PRIVATE manikin GTest::gtest_main)
    add_dependencies(${name} manikin_cli)
    if(name STREQUAL "test_soo_planner")
      # It times a cancel from another thread (within 10 ms): not beside another test program
      # competing for the two cores.
      gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
    else()
      gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
  # The physics tests also open the exported MJCF with MuJoCo itself; the collision tests
  # compare with plain FCL.
  target_link_libraries(test_physics PRIVATE mujoco::mujoco)
  target_link_libraries(test_collision PRIVATE fcl)
  target_link_libraries(test_studio PRIVATE Boost::headers)  # its HTTP and WebSocket clients
  # The CAD tests write their STEP and IGES files with Open CASCADE itself.
  if(TARGET test_cad_file)
    target_link_libraries(test_cad_file PRIVATE ${MANIKIN_OCCT_LIBS} TKPrim TKBO TKBool)
    target_include_directories(test_cad_file SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  endif()
  # The studio in a real browser: node's test runner with playwright-core driving Debian's
  # chromium (tests/browser/; it skips with a message where chromium is missing).
  if(NODE_EXECUTABLE AND EXISTS ${CMAKE_SOURCE_DIR}/tests/browser/studio.test.mjs)
    add_test(NAME browser_studio COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_SOURCE_DIR}/tests/browser/studio.test.mjs)
    set_tests_properties(browser_studio PROPERTIES
      ENVIRONMENT "MANIKIN_BIN=$<TARGET_FILE:manikin_cli>;MANIKIN_REPO=${CMAKE_SOURCE_DIR};SHOTS_DIR=${CMAKE_BINARY_DIR}/studio-shots"
      TIMEOUT 900 RUN_SERIAL TRUE)
  endif()
  # The layering: no source includes a header of a layer above its own.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME layers COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check-layers.py ${CMAKE_SOURCE_DIR})
  endif()
endif()

if(MANIKIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB MANIKIN_BENCH CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(src ${MANIKIN_BENCH})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${MANIKIN_WARNINGS})
    target_compile_definitions(${name} PRIVATE MANIKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    target_link_libraries(${name} PRIVATE manikin benchmark::benchmark)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  endforeach()
  # MuJoCo's forward kinematics is the kinematics benchmark's peer (it calls MuJoCo directly).
  target_link_libraries(bench_kinematics PRIVATE mujoco::mujoco)
  target_compile_definitions(bench_study PRIVATE MANIKIN_CLI="$<TARGET_FILE:manikin_cli>")
  target_link_libraries(bench_collision PRIVATE fcl)
  target_link_libraries(bench_manikin PRIVATE fcl)
  # The CAD benchmark builds its part with Open CASCADE and writes it as STEP.
  if(TARGET bench_cad)
    target_link_libraries(bench_cad PRIVATE ${MANIKIN_OCCT_LIBS} TKPrim TKBO TKBool)
    target_include_directories(bench_cad SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  endif()
  if(EXISTS ${CMAKE_SOURCE_DIR}/bench/compare_planners.cpp)
    add_executable(compare_planners bench/compare_planners.cpp)
    target_compile_options(compare_planners PRIVATE ${MANIKIN_WARNINGS})
    target_compile_definitions(compare_planners PRIVATE MANIKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    target_link_libraries(compare_planners PRIVATE manikin CLI11::CLI11)
    set_target_properties(compare_planners PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  endif()
endif()

# The Python package (python/, docs/python.md): pybind11 module `manikin._manikin`. Not in the
# sanitizer builds (a module loaded into an uninstrumented interpreter).
option(MANIKIN_BUILD_PYTHON "Build the Python package (pybind11, Debian's python3)" ON)
if(MANIKIN_BUILD_PYTHON AND NOT MANIKIN_TSAN AND NOT MANIKIN_ASAN)
  add_subdirectory(python)
endif()
