# Installs the build into a fresh prefix and runs `armtune simulate --set 2`
# from a folder with no problems/ in it: the installed binary must find the
# installed data folder (<prefix>/share/armtune/problems), not the source tree.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX} RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
if(NOT EXISTS ${PREFIX}/share/armtune/problems/set2.toml OR IS_SYMLINK ${PREFIX}/share/armtune/problems)
  message(FATAL_ERROR "the data folder was not installed as files: ${PREFIX}/share/armtune/problems")
endif()
file(MAKE_DIRECTORY ${PREFIX}/work)
execute_process(COMMAND ${PREFIX}/bin/armtune simulate --set 2 --json --out out WORKING_DIRECTORY ${PREFIX}/work
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "\"ise\"")
  message(FATAL_ERROR "installed armtune simulate --set 2 failed (${rc}): ${err}")
endif()
file(REMOVE_RECURSE ${PREFIX})
