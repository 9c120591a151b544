find_package(GTest REQUIRED)
include(GoogleTest)

# Shared helpers for tests (generated meshes, temp dirs, property checks).
file(GLOB LODE_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(lode_test_support STATIC ${LODE_TEST_SUPPORT})
target_include_directories(lode_test_support PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lode_test_support PUBLIC lode_engine GTest::gtest nlohmann_json::nlohmann_json)
# The real samples belong to other projects: they are read where they are, in ../shared beside the
# source tree (never copied into it; no_copies_test checks that).
get_filename_component(LODE_REAL_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data/real" ABSOLUTE)
target_compile_definitions(lode_test_support PUBLIC
  LODE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LODE_REAL_DATA_DIR="${LODE_REAL_DATA_DIR}"
  LODE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LODE_BINARY="$<TARGET_FILE:lode>")

# One executable per test file, so a failure names its area and files build independently.
file(GLOB LODE_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_file ${LODE_TEST_FILES})
  get_filename_component(name ${test_file} NAME_WE)
  add_executable(${name} ${test_file})
  target_link_libraries(${name} PRIVATE lode_test_support GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${LODE_WARNINGS} -Wno-conversion)
  add_dependencies(${name} lode)
  if(LODE_SANITIZE_THREAD)
    target_sources(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tsan/serial_tbb.cpp)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# ---- OMF 2 files Lode writes, checked independently: Python's zipfile, gzip and json and a small
# Thrift compact reader of the script's own (tests/omf_check.py). Debian's /usr/bin/python3 (the
# one on PATH may lack modules); skipped (77) without it. omf_test writes the files first.
target_compile_definitions(omf_test PRIVATE LODE_OMF_CHECK_DIR="${CMAKE_CURRENT_BINARY_DIR}/omf_check")
add_test(NAME omf_python_check
         COMMAND sh -c "[ -x /usr/bin/python3 ] || exit 77; \"$1\" --gtest_filter=OmfRoundTrip.WritesFilesForThePythonCheck >/dev/null && /usr/bin/python3 \"$2\" \"$3/lens.omf\" && /usr/bin/python3 \"$2\" \"$3/lines.omf\""
                 omf_python_check $<TARGET_FILE:omf_test> ${CMAKE_CURRENT_SOURCE_DIR}/omf_check.py
                 ${CMAKE_CURRENT_BINARY_DIR}/omf_check)
set_tests_properties(omf_python_check PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

# ---- .vtp files Lode writes, opened by VTK's own reader (tests/vtk_check.py); skipped (77), never
# passed, without Debian's python3-vtk9. vtk_test writes the files first.
target_compile_definitions(vtk_test PRIVATE LODE_VTK_CHECK_DIR="${CMAKE_CURRENT_BINARY_DIR}/vtk_check")
add_test(NAME vtk_reader_check
         COMMAND sh -c "[ -x /usr/bin/python3 ] || exit 77; /usr/bin/python3 -c 'import vtk' 2>/dev/null || { echo 'skipped: no python3-vtk9'; exit 77; }; \"$1\" --gtest_filter=VtkCli.UpdateWritesTheDisplacementField >/dev/null && /usr/bin/python3 \"$2\" \"$3\""
                 vtk_reader_check $<TARGET_FILE:vtk_test> ${CMAKE_CURRENT_SOURCE_DIR}/vtk_check.py
                 ${CMAKE_CURRENT_BINARY_DIR}/vtk_check)
set_tests_properties(vtk_reader_check PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# ---- the C API, compiled as C (tests/c_api_test.c), linked against the C++ engine ----
enable_language(C)
find_package(Threads REQUIRED)
add_executable(c_api_test c_api_test.c)
set_target_properties(c_api_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(c_api_test PRIVATE lode_engine Threads::Threads m)
target_compile_definitions(c_api_test PRIVATE LODE_REAL_DATA_DIR="${LODE_REAL_DATA_DIR}" _POSIX_C_SOURCE=200809L)
if(LODE_SANITIZE_THREAD)
  target_sources(c_api_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tsan/serial_tbb.cpp)
endif()
target_compile_options(c_api_test PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                       -Wstrict-prototypes -Wmissing-prototypes)
add_test(NAME c_api_test COMMAND c_api_test)
set_tests_properties(c_api_test PROPERTIES TIMEOUT 600)

# ---- the installed CMake package, used by a project outside the tree (tests/consumer) ----
set(LODE_CONSUMER_FLAGS "")
if(LODE_SANITIZE)
  set(LODE_CONSUMER_FLAGS "-fsanitize=address,undefined")
elseif(LODE_SANITIZE_THREAD)
  set(LODE_CONSUMER_FLAGS "-fsanitize=thread")
endif()
add_test(NAME consumer_package
         COMMAND ${CMAKE_COMMAND} -DLODE_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DLODE_BINARY=$<TARGET_FILE:lode>
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 "-DSANITIZE_FLAGS=${LODE_CONSUMER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_package PROPERTIES TIMEOUT 600)

# ---- `lode view` in a browser: headless chromium through playwright-core (tests/browser) ----
# Skipped, loudly, with exit 77 when node, /usr/bin/chromium or viewer/node_modules is missing.
add_test(NAME view_browser_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_view_browser_test.sh $<TARGET_FILE:lode>
                 ${CMAKE_CURRENT_BINARY_DIR}/view_browser_work)
set_tests_properties(view_browser_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
