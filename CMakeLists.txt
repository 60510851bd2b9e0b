cmake_minimum_required(VERSION 3.25)
project(armtune VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARMTUNE_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(ARMTUNE_NATIVE "Compile for this machine's CPU (-march=native): AVX2 for the metric pass" OFF)
option(ARMTUNE_BUILD_TESTS "Build the GoogleTest suite and the benchmarks" ON)

include(cmake/ArmtuneWarnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)

# --- armtune_core: model, control, simulation, metrics, problem files, reports.
# It links no optimizer library; optimizer adapters live in their own target.
add_library(armtune_core STATIC
  src/common/batch_kernels.cc
  src/model/two_link_arm.cc
  src/control/controller.cc
  src/control/pid_controller.cc
  src/control/pid_smc_controller.cc
  src/control/factory.cc
  src/sim/simulator.cc
  src/sim/trajectory_recorder.cc
  src/sim/problem_run.cc
  src/cost/metrics.cc
  src/io/angle_expr.cc
  src/io/problem_file.cc
  src/io/gains_json.cc
  src/io/atomic_file.cc
  src/io/sha256.cc
  src/report/simulate_report.cc
  src/report/gnuplot.cc
  src/tune/tuning_spec.cc
  src/tune/gain_codec.cc
  src/tune/objective.cc
  src/compare/compare.cc
)
target_include_directories(armtune_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(armtune_core PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
                                   PRIVATE tomlplusplus::tomlplusplus OpenSSL::Crypto)
target_compile_definitions(armtune_core PUBLIC ARMTUNE_VERSION="${PROJECT_VERSION}")
armtune_set_warnings(armtune_core)
# -fno-trapping-math lets GCC if-convert the comparisons in common/fast_math.h
# and vectorize the metric-grid loops. armtune never enables floating-point
# traps; unlike -ffast-math this keeps NaN/inf semantics and isfinite() intact.
target_compile_options(armtune_core PRIVATE -fno-trapping-math)
if(ARMTUNE_NATIVE)
  target_compile_options(armtune_core PUBLIC -march=native)
endif()

# --- armtune_tune: one adapter per optimization library, on top of the core.
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(Pagmo REQUIRED)
add_library(armtune_tune STATIC
  src/tune/tuner.cc
  src/tune/nlopt_tuner.cc
  src/tune/ceres_tuner.cc
  src/tune/versions.cc
  src/report/tune_report.cc
  src/pareto/pareto.cc
)
target_link_libraries(armtune_tune PUBLIC armtune_core PRIVATE NLopt::nlopt Ceres::ceres Pagmo::pagmo)
armtune_set_warnings(armtune_tune)

# --- the command-line tool
add_executable(armtune
  src/cli/main.cc
  src/cli/cli_common.cc
  src/cli/cmd_simulate.cc
  src/cli/cmd_tune.cc
  src/cli/progress.cc
  src/cli/cmd_compare.cc
  src/cli/cmd_pareto.cc
)
target_link_libraries(armtune PRIVATE armtune_tune CLI11::CLI11)
target_compile_definitions(armtune PRIVATE ARMTUNE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
armtune_set_warnings(armtune)

if(ARMTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
