find_package(benchmark REQUIRED)

file(GLOB LODE_BENCH_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(lode_bench_support STATIC ${LODE_BENCH_SUPPORT})
target_include_directories(lode_bench_support PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lode_bench_support PUBLIC lode_engine benchmark::benchmark)

# One binary per kernel family or pipeline: bench/<name>_bench.cpp -> bench_<name>.
file(GLOB LODE_BENCH_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(bench_file ${LODE_BENCH_FILES})
  get_filename_component(name ${bench_file} NAME_WE)
  string(REGEX REPLACE "_bench$" "" short ${name})
  add_executable(bench_${short} ${bench_file})
  target_link_libraries(bench_${short} PRIVATE lode_bench_support benchmark::benchmark_main)
  target_compile_options(bench_${short} PRIVATE ${LODE_WARNINGS} -Wno-conversion)
endforeach()
# bench_update runs the command itself as a process too (BM_UpdateProcess: its peak memory).
target_compile_definitions(bench_update PRIVATE LODE_BINARY="$<TARGET_FILE:lode>")
add_dependencies(bench_update lode)

# Lode against CGAL in one process (bench/cgal_compare.cpp). Only when Debian's libcgal-dev is
# installed, and never part of the default build (it takes minutes to compile): scripts/bench.sh
# installs CGAL and builds the target bench_cgal_compare.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(bench_cgal_compare EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/cgal_compare.cpp)
  target_link_libraries(bench_cgal_compare PRIVATE lode_bench_support CGAL::CGAL)
  target_compile_definitions(bench_cgal_compare PRIVATE CGAL_EIGEN3_ENABLED)
endif()

# The performance guard (bench/perf_guard.cpp): ratios measured in one run against plain
# baselines in the same process, each with its floor. A test of the Release build only (not
# under sanitizers, where timings mean nothing), run alone so the suite's other tests do not
# load the machine while it measures.
add_executable(perf_guard ${CMAKE_CURRENT_SOURCE_DIR}/perf_guard.cpp)
target_link_libraries(perf_guard PRIVATE lode_bench_support embree)
target_compile_options(perf_guard PRIVATE ${LODE_WARNINGS} -Wno-conversion)
if(LODE_BUILD_TESTS AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT LODE_SANITIZE AND NOT LODE_SANITIZE_THREAD)
  add_test(NAME perf_guard COMMAND perf_guard)
  set_tests_properties(perf_guard PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 LABELS perf)
  # The guard can fail: a Lode closest-point batch made 4x slower on purpose must be reported as
  # a regression (FAIL on that line, exit 1).
  add_test(NAME perf_guard_detects_regression COMMAND perf_guard --only closest_point --repeat 3)
  set_tests_properties(perf_guard_detects_regression PROPERTIES RUN_SERIAL TRUE TIMEOUT 120 LABELS perf
    ENVIRONMENT "LODE_PERF_GUARD_SLOW=closest_point=4"
    PASS_REGULAR_EXPRESSION "FAIL +closest_point .*perf_guard: a ratio regressed")
endif()
