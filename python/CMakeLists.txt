# The Python package `manikin` (docs/python.md): the pybind11 module `manikin._manikin` built
# against Debian's Python 3 (python3-dev, pybind11-dev), beside the package's pure-Python files
# in <build>/python/manikin, so that PYTHONPATH=<build>/python imports it from the build folder
# and `pip install --no-build-isolation ./python` installs it (python/build_backend.py takes the
# module from here).
# Debian's interpreter by default, which has python3-numpy, python3-pytest and
# python3-matplotlib; a pyenv python3 first on PATH (which the `layers` test may have found
# above) has none of them. Both are CPython 3.11 here: one ABI, so either can import the module.
if(EXISTS /usr/bin/python3)
  set(_manikin_default_python /usr/bin/python3)
else()
  find_program(_manikin_default_python python3)
endif()
set(MANIKIN_PYTHON "${_manikin_default_python}" CACHE FILEPATH "The Python the module is built for and tested with")
set(Python3_EXECUTABLE "${MANIKIN_PYTHON}")
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG HINTS /usr/lib/cmake/pybind11)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "The Python package is not built: Python 3 headers or pybind11 are missing (make deps installs python3-dev and pybind11-dev)")
  return()
endif()

set(MANIKIN_PY_OUT ${CMAKE_BINARY_DIR}/python/manikin)
file(GLOB MANIKIN_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (the layers it links are not LTO objects; GCC's LTO link
# only took longer and warned).
pybind11_add_module(_manikin NO_EXTRAS ${MANIKIN_PY_SOURCES})
# -Wno-maybe-uninitialized: GCC 12 warns inside pybind11's Eigen type caster (its `value =
# Type(...)` move of a fixed-size matrix, pybind11/eigen/matrix.h), a false positive that the
# warning's own location shows is in the system headers.
target_compile_options(_manikin PRIVATE ${MANIKIN_WARNINGS} -Wno-maybe-uninitialized)
target_link_libraries(_manikin PRIVATE manikin)
target_compile_definitions(_manikin PRIVATE MANIKIN_VERSION="${PROJECT_VERSION}")
set_target_properties(_manikin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MANIKIN_PY_OUT})
# The CAD reader's executable and the mesh reader's module beside the module (load_cad_file and
# load_mesh_file look there), and in the wheel.
add_dependencies(_manikin manikin_cad_reader manikin_mesh_reader)
add_custom_command(TARGET _manikin POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:manikin_cad_reader> ${MANIKIN_PY_OUT}/manikin-cad-reader
                   COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:manikin_mesh_reader> ${MANIKIN_PY_OUT}/manikin-mesh-reader.so)

# The package's pure-Python files beside the module (copied again whenever one changes).
file(GLOB MANIKIN_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/manikin/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/manikin/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/manikin/py.typed)
set(_copied)
foreach(f ${MANIKIN_PY_FILES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${MANIKIN_PY_OUT}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${MANIKIN_PY_OUT}/${n}
                     DEPENDS ${f} COMMENT "python/manikin/${n}")
  list(APPEND _copied ${MANIKIN_PY_OUT}/${n})
endforeach()
add_custom_target(manikin_python_files ALL DEPENDS ${_copied})
add_dependencies(_manikin manikin_python_files)

if(MANIKIN_BUILD_TESTS)
  # pytest from Debian (python3-pytest) on the package in the build folder. The tests call the
  # CLI (evaluation.json) and write into the build folder.
  add_test(NAME python_tests
           COMMAND ${MANIKIN_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MANIKIN_CLI=$<TARGET_FILE:manikin_cli>;MANIKIN_REPO=${CMAKE_SOURCE_DIR};MANIKIN_TEST_OUT=${CMAKE_BINARY_DIR}/python-tests;MPLBACKEND=Agg"
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    TIMEOUT 900 RUN_SERIAL TRUE)
endif()
