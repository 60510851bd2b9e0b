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
option(ARMTUNE_BUILD_BENCH "Build the benchmarks too (with the tests, when Google Benchmark is found)" ON)
option(ARMTUNE_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang; the \"fuzz\" preset)" OFF)
# The kernels' target_clones variants (AVX-512, AVX2, baseline) compute the
# same bits (below) and only cost compile time: the sanitizer and fuzz
# builds turn them off (rigid_chain.cc under ASan: 18 min with them, 6.5 min
# without, measured on the 2-core CI machine).
option(ARMTUNE_CLONES "Compile the kernels for AVX-512 and AVX2 as well, picked at load time (x86-64 Linux)" ON)
if(NOT ARMTUNE_CLONES)
  add_compile_definitions(ARMTUNE_NO_CLONES)
endif()

include(cmake/ArmtuneWarnings.cmake)

# The same bits on every CPU (docs/design.md, "Reproducible bits"): no
# contraction of a * b + c into a fused multiply-add, which rounds once where
# the written expression rounds twice. GCC contracts by default in C++ and
# clang within an expression, and both would do so in the AVX2 and AVX-512
# target_clones variants only, so a result would depend on the CPU that ran
# it. With contraction off every variant computes exactly the baseline's
# operations (GCC reassociates nothing without -ffast-math, so vectorized
# loops keep the scalar order). Every target of this tree gets it: the
# library, the tests, the Python module and the fuzzers.
add_compile_options(-ffp-contract=off)
# common/lanes.h passes four-double vectors between always-inlined functions
# only; GCC's note that such a parameter would change the ABI between the
# baseline and the AVX variants does not apply to code that is never called.
add_compile_options(-Wno-psabi)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
# URDF arms (SPEC section 10): urdfdom reads the file, Orocos KDL evaluates the dynamics.
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)

option(ARMTUNE_WITH_NLOPT "Build the NLopt adapter (the default tuning pipeline and the epsilon-constraint sweep)" ON)
option(ARMTUNE_WITH_CERES "Build the Ceres adapter (--optimizer ceres)" ON)
option(ARMTUNE_WITH_PAGMO "Build armtune pareto (pagmo2)" ON)
option(ARMTUNE_WITH_PYTHON "Build the Python module armtune (pybind11), when pybind11 is found" ON)
if(ARMTUNE_WITH_PYTHON)
  # Debian's python3 (the one its python3-numpy and python3-pytest serve),
  # unless the user names another interpreter.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(NOT pybind11_FOUND OR NOT Python3_FOUND)
    message(STATUS "pybind11 or Python 3 not found: the Python module is not built")
    set(ARMTUNE_WITH_PYTHON OFF)
  else()
    # The module is a shared object that links the static layers: compile
    # them position-independent; -fno-semantic-interposition keeps calls
    # between armtune's own functions direct, as in a non-PIC build.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()

# Layers, each a target named after its folder(s); a layer includes only the
# ones before it (tests/layering_test.cc checks the #includes):
#   armtune_core     common io model control cost sim   (no optimizer, no report)
#   armtune_tune     tune      (+ NLopt and Ceres adapters when enabled)
#   armtune_ident    ident     identification from logs: regressor, filters, fits
#   armtune_compare  compare
#   armtune_pareto   pareto    (pagmo)
#   armtune_problem  problem   the problem file: the one header with every section
#   armtune_report   report    every file a command writes (formats results; simulates nothing)
#   armtune_runs     runs      the runs behind a report: nominal pairs, the robust check, verify
#   armtune          cli
add_library(armtune_core STATIC
  src/common/batch_kernels.cc
  src/common/cluster.cc
  src/common/input_file.cc
  src/io/angle_expr.cc
  src/io/toml_archive.cc
  src/io/sha256.cc
  src/io/json_file.cc
  src/model/two_link_arm.cc
  src/model/chain_arm.cc
  src/model/rigid_chain.cc
  src/model/arm.cc
  src/model/uncertainty.cc
  src/control/reference.cc
  src/control/control_options.cc
  src/control/controller.cc
  src/control/pid_controller.cc
  src/control/pid_smc_controller.cc
  src/control/factory.cc
  src/cost/metrics.cc
  src/cost/metric_key.cc
  src/sim/simulator.cc
  src/sim/trajectory_recorder.cc
  src/sim/run_case.cc
  src/sim/lane_plant.cc
)
target_include_directories(armtune_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# KDL and urdfdom are private: only model/chain_arm.cc includes them.
target_link_libraries(armtune_core PUBLIC Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                                   PRIVATE OpenSSL::Crypto urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES})
target_compile_definitions(armtune_core PUBLIC ARMTUNE_VERSION="${PROJECT_VERSION}")
armtune_set_warnings(armtune_core)
# -fno-trapping-math lets GCC if-convert the comparisons in common/fast_math.h
# and vectorize the metric-grid loops. armtune never enables floating-point
# traps; unlike -ffast-math this keeps NaN/inf semantics and isfinite() intact.
target_compile_options(armtune_core PRIVATE -fno-trapping-math)
# MPI (SPEC section 12): one binary that runs alone or under mpirun; only
# common/cluster.cc includes mpi.h.
option(ARMTUNE_WITH_MPI "Run batches across the ranks of an MPI job (Open MPI), when MPI is found" ON)
if(ARMTUNE_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only: no libmpi_cxx
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "MPI not found: armtune runs on one machine only")
    set(ARMTUNE_WITH_MPI OFF)
  else()
    target_link_libraries(armtune_core PRIVATE MPI::MPI_CXX)
    set_source_files_properties(src/common/cluster.cc PROPERTIES COMPILE_DEFINITIONS ARMTUNE_HAVE_MPI)
  endif()
endif()
# The fuzz build (clang) compiles the chain kernels with AddressSanitizer and
# coverage but without UBSan: clang's UBSan checks on their unrolled code take
# that one file from 49 s to 470 s of compile (-O2 and -O1 alike), most of the
# fuzz stage's build. The kernels convert no floating-point value to an
# integer and index by the chain's fixed joint count; the sanitizer preset
# (GCC) keeps UBSan on them over the whole test suite.
if(ARMTUNE_FUZZ AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set_source_files_properties(src/model/rigid_chain.cc
                              PROPERTIES COMPILE_OPTIONS "-fno-sanitize=undefined,float-cast-overflow")
endif()
if(ARMTUNE_NATIVE)
  target_compile_options(armtune_core PUBLIC -march=native)
  target_compile_definitions(armtune_core PRIVATE ARMTUNE_NO_CLONES)  # one build for this CPU: no clones
endif()

# --- armtune_tune: tuning spec, decision vector, objective, tuner; one adapter
# file per optimization library, each behind its option.
add_library(armtune_tune STATIC
  src/tune/tuning_spec.cc
  src/tune/gain_codec.cc
  src/tune/objective.cc
  src/tune/tuner.cc
  src/tune/versions.cc
  src/tune/adapters_missing.cc
)
target_link_libraries(armtune_tune PUBLIC armtune_core nlohmann_json::nlohmann_json)
if(ARMTUNE_WITH_NLOPT)
  find_package(NLopt REQUIRED)
  target_sources(armtune_tune PRIVATE src/tune/nlopt_tuner.cc)
  target_link_libraries(armtune_tune PRIVATE NLopt::nlopt)
  target_compile_definitions(armtune_tune PUBLIC ARMTUNE_HAVE_NLOPT)
endif()
if(ARMTUNE_WITH_CERES)
  find_package(Ceres REQUIRED)
  target_sources(armtune_tune PRIVATE src/tune/ceres_tuner.cc)
  target_link_libraries(armtune_tune PRIVATE Ceres::ceres)
  target_compile_definitions(armtune_tune PUBLIC ARMTUNE_HAVE_CERES)
endif()
armtune_set_warnings(armtune_tune)

# --- armtune_ident: identification from logs (SPEC section 14)
add_library(armtune_ident STATIC
  src/ident/regressor.cc
  src/ident/householder.cc
  src/ident/filter.cc
  src/ident/robot_log.cc
  src/ident/fourier.cc
  src/ident/base_parameters.cc
  src/ident/identify.cc
  src/ident/excitation_spec.cc
  src/ident/robot_bag.cc
)
target_link_libraries(armtune_ident PUBLIC armtune_core)
# Robot logs as robots record them (SPEC section 16), each format behind its
# option and built when its libraries are found: ROS 2 bags (SQLite, Fast
# CDR, yaml-cpp for metadata.yaml) and ROS 1 bags (Debian's rosbag storage).
option(ARMTUNE_WITH_ROS2_BAGS "Read ROS 2 bags (sqlite3 storage) as robot logs (SQLite, Fast CDR, yaml-cpp)" ON)
if(ARMTUNE_WITH_ROS2_BAGS)
  find_package(SQLite3)
  find_package(fastcdr CONFIG QUIET)
  find_package(yaml-cpp CONFIG QUIET)
  if(SQLite3_FOUND AND fastcdr_FOUND AND yaml-cpp_FOUND)
    target_sources(armtune_ident PRIVATE src/ident/ros2_bag.cc)
    target_link_libraries(armtune_ident PRIVATE SQLite::SQLite3 fastcdr yaml-cpp)
    target_compile_definitions(armtune_ident PUBLIC ARMTUNE_HAVE_ROS2_BAGS)
  else()
    message(STATUS "SQLite, Fast CDR or yaml-cpp not found (libsqlite3-dev, libfastcdr-dev, libyaml-cpp-dev): no ROS 2 bags")
    set(ARMTUNE_WITH_ROS2_BAGS OFF)
  endif()
endif()
option(ARMTUNE_WITH_ROS1_BAGS "Read ROS 1 bags as robot logs (Debian's librosbag-dev, libsensor-msgs-dev)" ON)
if(ARMTUNE_WITH_ROS1_BAGS)
  # Found by hand, not with find_package(rosbag_storage): Debian's catkin
  # config pulls in pluginlib and ament, which run a Python module that the
  # configuring interpreter may lack. The message types need roscpp's
  # serialization and time besides the storage library.
  find_path(ARMTUNE_ROSBAG_INCLUDE rosbag/bag.h)
  find_path(ARMTUNE_SENSOR_MSGS_INCLUDE sensor_msgs/JointState.h)
  # rosbag/bag.h includes pluginlib (for its encryption plugins), which
  # Debian installs with its dependencies each in a folder of its own.
  set(ARMTUNE_ROS1_INCLUDES ${ARMTUNE_ROSBAG_INCLUDE} ${ARMTUNE_SENSOR_MSGS_INCLUDE})
  set(ARMTUNE_ROS1_HEADERS_FOUND ON)
  foreach(header pluginlib/class_loader.hpp class_loader/class_loader.hpp rcutils/allocator.h
                 rcpputils/shared_library.hpp ament_index_cpp/get_package_prefix.hpp)
    get_filename_component(part ${header} DIRECTORY)
    find_path(ARMTUNE_ROS1_${part}_INCLUDE ${header} PATH_SUFFIXES ${part})
    if(ARMTUNE_ROS1_${part}_INCLUDE)
      list(APPEND ARMTUNE_ROS1_INCLUDES ${ARMTUNE_ROS1_${part}_INCLUDE})
    else()
      set(ARMTUNE_ROS1_HEADERS_FOUND OFF)
    endif()
  endforeach()
  find_library(ARMTUNE_ROSBAG_STORAGE_LIB rosbag_storage)
  find_library(ARMTUNE_ROSTIME_LIB rostime)
  find_library(ARMTUNE_ROSCPP_SERIALIZATION_LIB roscpp_serialization)
  find_library(ARMTUNE_CPP_COMMON_LIB cpp_common)
  find_package(Boost)
  if(ARMTUNE_ROSBAG_INCLUDE AND ARMTUNE_SENSOR_MSGS_INCLUDE AND ARMTUNE_ROS1_HEADERS_FOUND AND ARMTUNE_ROSBAG_STORAGE_LIB
     AND ARMTUNE_ROSTIME_LIB
     AND ARMTUNE_ROSCPP_SERIALIZATION_LIB AND ARMTUNE_CPP_COMMON_LIB AND Boost_FOUND)
    set(ARMTUNE_ROS1_LIBS ${ARMTUNE_ROSBAG_STORAGE_LIB} ${ARMTUNE_ROSCPP_SERIALIZATION_LIB} ${ARMTUNE_ROSTIME_LIB}
                          ${ARMTUNE_CPP_COMMON_LIB} Boost::headers)
    target_sources(armtune_ident PRIVATE src/ident/ros1_bag.cc)
    # ROS 1's message headers use std::allocator<void>::rebind, gone in C++20.
    set_source_files_properties(src/ident/ros1_bag.cc PROPERTIES COMPILE_OPTIONS -std=c++17)
    target_include_directories(armtune_ident SYSTEM PRIVATE ${ARMTUNE_ROS1_INCLUDES})
    target_link_libraries(armtune_ident PRIVATE ${ARMTUNE_ROS1_LIBS})
    target_compile_definitions(armtune_ident PUBLIC ARMTUNE_HAVE_ROS1_BAGS)
  else()
    message(STATUS "rosbag storage or sensor_msgs not found (librosbag-dev, libsensor-msgs-dev): no ROS 1 bags")
    set(ARMTUNE_WITH_ROS1_BAGS OFF)
  endif()
endif()
if(ARMTUNE_WITH_NLOPT)  # armtune excite: the search over the Fourier coefficients
  find_package(NLopt REQUIRED)
  target_sources(armtune_ident PRIVATE src/ident/excitation.cc)
  target_link_libraries(armtune_ident PRIVATE NLopt::nlopt)
  target_compile_definitions(armtune_ident PUBLIC ARMTUNE_HAVE_EXCITE)
endif()
if(ARMTUNE_WITH_CERES)  # the physically consistent standard parameters
  find_package(Ceres REQUIRED)
  target_sources(armtune_ident PRIVATE src/ident/consistent.cc)
  target_link_libraries(armtune_ident PRIVATE Ceres::ceres)
  target_compile_definitions(armtune_ident PUBLIC ARMTUNE_HAVE_CONSISTENT)
endif()
armtune_set_warnings(armtune_ident)

add_library(armtune_compare STATIC src/compare/compare_spec.cc src/compare/compare.cc)
target_link_libraries(armtune_compare PUBLIC armtune_core nlohmann_json::nlohmann_json)
armtune_set_warnings(armtune_compare)

# The [pareto] spec has no pagmo in it: problem files parse in every build.
add_library(armtune_pareto_spec STATIC src/pareto/pareto_spec.cc)
target_link_libraries(armtune_pareto_spec PUBLIC armtune_tune)
armtune_set_warnings(armtune_pareto_spec)
if(ARMTUNE_WITH_PAGMO)
  find_package(Pagmo REQUIRED)
  add_library(armtune_pareto STATIC src/pareto/pareto.cc)
  target_link_libraries(armtune_pareto PUBLIC armtune_pareto_spec armtune_tune PRIVATE Pagmo::pagmo)
  armtune_set_warnings(armtune_pareto)
endif()

add_library(armtune_problem STATIC src/problem/problem_file.cc)
target_link_libraries(armtune_problem PUBLIC armtune_core armtune_tune armtune_compare armtune_pareto_spec armtune_ident)
armtune_set_warnings(armtune_problem)

add_library(armtune_report STATIC
  src/report/report_folder.cc
  src/report/gnuplot.cc
  src/report/gains_json.cc
  src/report/simulate_report.cc
  src/report/tune_report.cc
  src/report/compare_report.cc
  src/report/export.cc
  src/report/identify_report.cc
  src/report/excite_report.cc
)
target_link_libraries(armtune_report PUBLIC armtune_problem nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto)
if(ARMTUNE_WITH_PAGMO)
  target_sources(armtune_report PRIVATE src/report/pareto_report.cc)
  target_link_libraries(armtune_report PUBLIC armtune_pareto)
endif()
armtune_set_warnings(armtune_report)

add_library(armtune_runs STATIC src/runs/tune_runs.cc src/runs/requests.cc src/runs/replay.cc)
target_link_libraries(armtune_runs PUBLIC armtune_report)
armtune_set_warnings(armtune_runs)

# --- the command-line tool
add_executable(armtune
  src/cli/main.cc
  src/cli/commands.cc
  src/cli/cli_common.cc
  src/cli/cmd_simulate.cc
  src/cli/cmd_tune.cc
  src/cli/progress.cc
  src/cli/cmd_compare.cc
  src/cli/cmd_export.cc
  src/cli/cmd_identify.cc
  src/cli/cmd_excite.cc
)
target_link_libraries(armtune PRIVATE armtune_runs CLI11::CLI11)
# `--set N` reads problems/setN.toml from ./problems, $ARMTUNE_DATA_DIR/problems,
# or the data folder beside the binary: <prefix>/share/armtune when
# installed, <build>/share/armtune (a link to the source tree's problems/) in
# a build tree. No path is compiled in.
include(GNUInstallDirs)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/share/armtune)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/problems ${CMAKE_CURRENT_BINARY_DIR}/share/armtune/problems SYMBOLIC)
install(TARGETS armtune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY problems DESTINATION ${CMAKE_INSTALL_DATADIR}/armtune)
# armtune serve (SPEC section 15): cpp-httplib for the server, Debian's
# Chart.js for the page's charts, both found here; the page and the chart
# library are served from share/armtune/web beside the binary.
option(ARMTUNE_WITH_SERVE "Build armtune serve, the tuner in a browser (libcpp-httplib-dev, libjs-chart.js)" ON)
if(ARMTUNE_WITH_SERVE)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib)
  endif()
  find_file(ARMTUNE_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
  if(HTTPLIB_FOUND AND ARMTUNE_CHARTJS)
    target_sources(armtune PRIVATE src/cli/cmd_serve.cc)
    target_link_libraries(armtune PRIVATE PkgConfig::HTTPLIB OpenSSL::Crypto)
    target_compile_definitions(armtune PRIVATE ARMTUNE_HAVE_SERVE)
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/share/armtune/web)
    foreach(f index.html app.js)
      file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/web/${f} ${CMAKE_CURRENT_BINARY_DIR}/share/armtune/web/${f} SYMBOLIC)
    endforeach()
    file(CREATE_LINK ${ARMTUNE_CHARTJS} ${CMAKE_CURRENT_BINARY_DIR}/share/armtune/web/chart.min.js SYMBOLIC)
    install(FILES web/index.html web/app.js ${ARMTUNE_CHARTJS} DESTINATION ${CMAKE_INSTALL_DATADIR}/armtune/web)
  else()
    message(STATUS "cpp-httplib or Chart.js not found (libcpp-httplib-dev, libjs-chart.js): no armtune serve")
    set(ARMTUNE_WITH_SERVE OFF)
  endif()
endif()
if(ARMTUNE_WITH_PAGMO)
  target_sources(armtune PRIVATE src/cli/cmd_pareto.cc)
  target_compile_definitions(armtune PRIVATE ARMTUNE_HAVE_PAGMO)
endif()
armtune_set_warnings(armtune)

if(ARMTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ARMTUNE_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(ARMTUNE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
