find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# Independent reference integrators (Boost.Odeint) shared by tests and benchmarks.
add_library(armtune_testsupport STATIC support/boost_reference.cc)
target_include_directories(armtune_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(armtune_testsupport PUBLIC armtune_core Boost::headers)

add_executable(armtune_bench bench/bench_main.cc)
target_link_libraries(armtune_bench PRIVATE armtune_testsupport benchmark::benchmark)
target_compile_definitions(armtune_bench PRIVATE ARMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
