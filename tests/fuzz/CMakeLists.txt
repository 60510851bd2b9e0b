# libFuzzer harnesses (clang; see the "fuzz" preset). The libraries are
# compiled with -fsanitize=fuzzer-no-link,address,undefined by the preset's
# flags; each harness links the fuzzer's main.
set(targets problem gains report urdf log)
if(ARMTUNE_WITH_ROS2_BAGS)
  list(APPEND targets bag)  # the JointState CDR decoder (Fast CDR) and the log it makes
endif()
foreach(target ${targets})
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE armtune_runs)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
