# Test-only dependencies: GoogleTest, Boost (Odeint, the second integrator
# of the tests) and Google Benchmark (the benchmarks, built when found).
find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(benchmark)
# yaml-cpp: the exported YAML is parsed by a library other than its writer.
find_package(yaml-cpp REQUIRED)
include(GoogleTest)

# Independent reference integrators (Boost.Odeint) shared by tests and benchmarks.
add_library(armtune_testsupport STATIC support/boost_reference.cc)
target_include_directories(armtune_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(armtune_testsupport PUBLIC armtune_core Boost::headers)

# The core's tests: model, metrics, integrator, simulator, problem files,
# reports, the layering rule and the simulate command. They build and pass
# with every optimizer library switched off (ARMTUNE_WITH_*=OFF).
add_executable(armtune_core_tests
  layering_test.cc
  common/fast_math_test.cc
  common/cluster_test.cc
  common/input_file_test.cc
  model/arm_test.cc
  model/two_link_arm_test.cc
  model/chain_arm_test.cc
  model/rigid_chain_test.cc
  cost/metrics_test.cc
  sim/dopri5_test.cc
  sim/simulator_test.cc
  sim/lanes_test.cc
  sim/urdf_equivalence_test.cc
  sim/fast_dynamics_runs_test.cc
  model/drives_test.cc
  sim/paper_cases_test.cc
  control/tracking_test.cc
  problem/problem_file_test.cc
  problem/problem_reference_test.cc
  report/report_test.cc
  cli/cli_test.cc
  cli/export_test.cc
  cli/usage_doc_test.cc
)
target_link_libraries(armtune_core_tests PRIVATE armtune_testsupport armtune_runs GTest::gtest_main
                                                urdfdom::urdfdom_model yaml-cpp)
target_compile_definitions(armtune_core_tests PRIVATE ARMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                      ARMTUNE_BIN="$<TARGET_FILE:armtune>")
add_dependencies(armtune_core_tests armtune)
gtest_discover_tests(armtune_core_tests DISCOVERY_TIMEOUT 60)

# Identification: the regressor, the log reader, the filters, the fits.
add_executable(armtune_ident_tests
  ident/regressor_test.cc
  ident/filter_test.cc
  ident/robot_log_test.cc
  ident/identify_test.cc
  ident/identify_cli_test.cc
  ident/identified_urdf_test.cc
)
if(ARMTUNE_WITH_NLOPT)
  target_sources(armtune_ident_tests PRIVATE ident/excite_test.cc)
endif()
if(ARMTUNE_WITH_CERES)
  target_sources(armtune_ident_tests PRIVATE ident/consistent_test.cc ident/identified_draws_test.cc ident/replay_test.cc
                                                  ident/worked_example_test.cc)
endif()
# Bags: written by the tests with the libraries robots write them with.
target_sources(armtune_ident_tests PRIVATE ident/robot_bag_test.cc)
if(ARMTUNE_WITH_ROS2_BAGS)
  target_sources(armtune_ident_tests PRIVATE ident/ros2_bag_writer.cc)
  target_link_libraries(armtune_ident_tests PRIVATE SQLite::SQLite3)
endif()
if(ARMTUNE_WITH_ROS1_BAGS)
  target_sources(armtune_ident_tests PRIVATE ident/ros1_bag_writer.cc)
  set_source_files_properties(ident/ros1_bag_writer.cc PROPERTIES COMPILE_OPTIONS -std=c++17)
  target_include_directories(armtune_ident_tests SYSTEM PRIVATE ${ARMTUNE_ROS1_INCLUDES})
  target_link_libraries(armtune_ident_tests PRIVATE ${ARMTUNE_ROS1_LIBS})
endif()
target_link_libraries(armtune_ident_tests PRIVATE armtune_ident armtune_problem armtune_testsupport GTest::gtest_main)
target_compile_definitions(armtune_ident_tests PRIVATE ARMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       ARMTUNE_BIN="$<TARGET_FILE:armtune>")
add_dependencies(armtune_ident_tests armtune)
gtest_discover_tests(armtune_ident_tests DISCOVERY_TIMEOUT 60)

# The install rules: binary and data folder, and --set N found beside the binary.
add_test(NAME Install.SetTwoRunsFromTheInstalledDataFolder
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)

# armtune serve in a real headless browser (Debian's chromium and
# chromedriver, python3-selenium): a slider moved and the page's metrics against
# simulate --json; a tune, its saved report verified and exported; compare
# against compare --json; a Pareto point clicked, a front run and saved against
# armtune pareto; the security rules; Ctrl-C. Registered when all are here.
if(ARMTUNE_WITH_SERVE AND EXISTS /usr/bin/chromium AND EXISTS /usr/bin/chromedriver AND EXISTS /usr/bin/python3)
  execute_process(COMMAND /usr/bin/python3 -c "import selenium" RESULT_VARIABLE ARMTUNE_NO_SELENIUM OUTPUT_QUIET ERROR_QUIET)
  if(ARMTUNE_NO_SELENIUM EQUAL 0)
    add_test(NAME Serve.BrowserPageAgainstTheCliSecurityAndCtrlC
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve/browser_test.py $<TARGET_FILE:armtune>
                     ${CMAKE_CURRENT_BINARY_DIR}/serve-test --screenshot ${CMAKE_CURRENT_BINARY_DIR}/serve-test/serve.png)
    set_tests_properties(Serve.BrowserPageAgainstTheCliSecurityAndCtrlC PROPERTIES TIMEOUT 300)
  else()
    message(STATUS "python3-selenium not found: the browser test of armtune serve is not registered")
  endif()
endif()

# Its own binary: it replaces the global operator new to count allocations.
add_executable(armtune_noalloc_test sim/no_alloc_test.cc)
target_link_libraries(armtune_noalloc_test PRIVATE armtune_problem GTest::gtest_main)
target_compile_definitions(armtune_noalloc_test PRIVATE ARMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(armtune_noalloc_test)

# Tuning, compare and Pareto: they need the optimizer libraries.
if(ARMTUNE_WITH_NLOPT AND ARMTUNE_WITH_CERES AND ARMTUNE_WITH_PAGMO)
  add_executable(armtune_tests
    cli/tune_cli_test.cc
    cli/results_test.cc
    tune/adapters_test.cc
    tune/objective_test.cc
    tune/tune_test.cc
    tune/robust_test.cc
    cli/robust_cli_test.cc
    cli/reliability_test.cc
    cli/kill_test.cc
    cli/tracking_cli_test.cc
    cli/urdf_cli_test.cc
    cli/hostile_input_test.cc
    cli/tour_test.cc
    compare/compare_test.cc
    pareto/pareto_test.cc
    runs/requests_test.cc
  )
  target_link_libraries(armtune_tests PRIVATE armtune_testsupport armtune_runs GTest::gtest_main)
  target_compile_definitions(armtune_tests PRIVATE ARMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   ARMTUNE_BIN="$<TARGET_FILE:armtune>")
  add_dependencies(armtune_tests armtune)
  gtest_discover_tests(armtune_tests DISCOVERY_TIMEOUT 60)

  # armtune under mpirun: its own binary, registered only when MPI is built in.
  if(ARMTUNE_WITH_MPI AND MPIEXEC_EXECUTABLE)
    add_executable(armtune_mpi_tests cli/mpi_cli_test.cc)
    target_link_libraries(armtune_mpi_tests PRIVATE GTest::gtest_main)
    if(ARMTUNE_WITH_ROS2_BAGS)  # a bag read on rank 0 only
      target_sources(armtune_mpi_tests PRIVATE ident/ros2_bag_writer.cc)
      target_link_libraries(armtune_mpi_tests PRIVATE armtune_ident SQLite::SQLite3)
    endif()
    target_include_directories(armtune_mpi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(armtune_mpi_tests PRIVATE ARMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                         ARMTUNE_BIN="$<TARGET_FILE:armtune>"
                                                         ARMTUNE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    add_dependencies(armtune_mpi_tests armtune)
    # Serial: three ranks on two cores would starve the timed tests (the Ctrl-C bounds) beside them.
    gtest_discover_tests(armtune_mpi_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS mpi RUN_SERIAL TRUE)
  endif()

  if(benchmark_FOUND AND ARMTUNE_BUILD_BENCH)
    add_executable(armtune_bench bench/bench_main.cc)
    target_link_libraries(armtune_bench PRIVATE armtune_testsupport armtune_problem armtune_ident benchmark::benchmark)
    target_compile_definitions(armtune_bench PRIVATE ARMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    if(ARMTUNE_WITH_MPI AND MPIEXEC_EXECUTABLE)
      target_compile_definitions(armtune_bench PRIVATE ARMTUNE_BIN="$<TARGET_FILE:armtune>"
                                                       ARMTUNE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
      # The layer's collectives alone, run under mpirun (docs/cluster.md).
      add_executable(armtune_bench_collectives bench/bench_collectives.cc)
      target_link_libraries(armtune_bench_collectives PRIVATE armtune_core)
    endif()
  else()
    message(STATUS "Google Benchmark not found: tests/bench is not built")
  endif()
endif()

# The same bits on other CPU levels: simulate --json of every shipped problem
# and verify of every committed tuning report, natively against qemu-user
# emulating the x86-64 baseline (qemu64, no FMA) and Haswell (AVX2 + FMA).
# Skipped (exit 77) without qemu-x86_64 (Debian's qemu-user); the Haswell ones
# also on an x86-64-v3 host without v4, which runs those variants natively.
file(GLOB_RECURSE armtune_committed_reports RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/results/*/report.json)
list(SORT armtune_committed_reports)
foreach(cpu qemu64 Haswell)
  add_test(NAME CpuLevels.SimulateJson.${cpu}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cpu_levels/check.sh $<TARGET_FILE:armtune> ${PROJECT_SOURCE_DIR} ${cpu} simulate)
  set(nominal_reports "")
  set(robust_nominal "")
  foreach(report ${armtune_committed_reports})
    if(report MATCHES "robust" AND (NOT cpu STREQUAL "qemu64" OR NOT report MATCHES "^results/set2/"))
      # Robust training and validation re-run emulated cost 30 to 140 s a report: on the baseline
      # CPU level only, whose arithmetic (no FMA) and libm builds differ most from this machine's,
      # and for set 2's two reports only: set 1's run the same code (the built-in arm's lanes) on
      # other numbers, and the PUMA 560 with drives (200 validation plants of 0.13 s each) would
      # take about 13 minutes emulated. Every other robust report's nominal runs.
      list(APPEND robust_nominal ${PROJECT_SOURCE_DIR}/${report})
    elseif(report MATCHES "robust")
      # A robust report re-runs its training and validation plants: a test of its own.
      string(REGEX REPLACE "^results/([^/]+)/([^/]+)/report.json$" "\\1.\\2" name ${report})
      add_test(NAME CpuLevels.Verify.${cpu}.${name}
               COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cpu_levels/check.sh $<TARGET_FILE:armtune> ${PROJECT_SOURCE_DIR} ${cpu}
                       verify ${PROJECT_SOURCE_DIR}/${report})
      # COST: ctest starts the costliest tests first (on a fresh clone, with no timings recorded yet,
      # from this property), so that the emulated runs do not come last and leave a core idle.
      set_tests_properties(CpuLevels.Verify.${cpu}.${name} PROPERTIES SKIP_RETURN_CODE 77 LABELS cpu-levels COST 100)
    else()
      list(APPEND nominal_reports ${PROJECT_SOURCE_DIR}/${report})
    endif()
  endforeach()
  if(robust_nominal)
    add_test(NAME CpuLevels.Verify.${cpu}.RobustReportsNominalRuns
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cpu_levels/check.sh $<TARGET_FILE:armtune> ${PROJECT_SOURCE_DIR} ${cpu}
                     verify-nominal ${robust_nominal})
    set_tests_properties(CpuLevels.Verify.${cpu}.RobustReportsNominalRuns
                         PROPERTIES SKIP_RETURN_CODE 77 LABELS cpu-levels COST 100)
  endif()
  add_test(NAME CpuLevels.Verify.${cpu}.NominalReports
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cpu_levels/check.sh $<TARGET_FILE:armtune> ${PROJECT_SOURCE_DIR} ${cpu}
                   verify ${nominal_reports})
  set_tests_properties(CpuLevels.SimulateJson.${cpu} CpuLevels.Verify.${cpu}.NominalReports
                       PROPERTIES SKIP_RETURN_CODE 77 LABELS cpu-levels COST 150)
endforeach()

# Extra compile flags for the test programs' own sources: not for the library they test, nor for the
# support library (whose reference integrators and models compute). The sanitizer preset sets -O0:
# test sources are most of that build, they compile about 2.5 times faster unoptimized under
# AddressSanitizer (docs/testing.md), and the work they check runs in the library, still at -O1.
set(ARMTUNE_TEST_CODE_FLAGS "" CACHE STRING "Extra compile flags for the test programs' own sources")
if(ARMTUNE_TEST_CODE_FLAGS)
  separate_arguments(armtune_test_code_flags NATIVE_COMMAND "${ARMTUNE_TEST_CODE_FLAGS}")
  foreach(t armtune_core_tests armtune_ident_tests armtune_tests armtune_mpi_tests)
    if(TARGET ${t})
      target_compile_options(${t} PRIVATE ${armtune_test_code_flags})
    endif()
  endforeach()
endif()
