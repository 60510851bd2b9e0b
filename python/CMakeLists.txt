# The Python module `armtune` (pybind11): importable from the build tree as
# PYTHONPATH=build/python, installed by `cmake --install` under
# <prefix>/lib/python3/dist-packages with its type stub.
# NO_EXTRAS: no LTO (the layers are not LTO objects) and no stripping.
pybind11_add_module(armtune_python NO_EXTRAS armtune_module.cc)
set_target_properties(armtune_python PROPERTIES OUTPUT_NAME armtune LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(armtune_python PRIVATE armtune_runs)
if(ARMTUNE_WITH_PAGMO)
  target_compile_definitions(armtune_python PRIVATE ARMTUNE_HAVE_PAGMO)
endif()
armtune_set_warnings(armtune_python)
# The stub beside the module, so editors and help() see the signatures.
configure_file(armtune.pyi ${PROJECT_BINARY_DIR}/python/armtune.pyi COPYONLY)
set(ARMTUNE_PYTHON_DIR lib/python3/dist-packages CACHE STRING "Where cmake --install puts the Python module (under the prefix)")
install(TARGETS armtune_python LIBRARY DESTINATION ${ARMTUNE_PYTHON_DIR})
install(FILES armtune.pyi DESTINATION ${ARMTUNE_PYTHON_DIR})

if(ARMTUNE_BUILD_TESTS)
  find_program(ARMTUNE_PYTEST NAMES pytest-3 pytest)
  if(ARMTUNE_PYTEST)
    add_test(NAME Python.Pytest
             COMMAND ${ARMTUNE_PYTEST} -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(Python.Pytest PROPERTIES
                         ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ARMTUNE_BIN=$<TARGET_FILE:armtune>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1;GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4"
                         TIMEOUT 900)
  else()
    message(STATUS "pytest not found: the Python module's tests are not registered")
  endif()
endif()
