cmake_minimum_required(VERSION 3.25)
project(lode VERSION 0.1.0 LANGUAGES CXX)

option(LODE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LODE_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(LODE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LODE_SANITIZE_THREAD "Build with ThreadSanitizer (the tsan preset; scripts/tsan.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# The fixed stack, all from Debian 12 packages.
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(FastFloat REQUIRED)
find_package(CLI11 REQUIRED)
# OpenVDB ships a Find module (it also needs Boost.Iostreams, Blosc, TBB).
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

# Optional faster sparse Cholesky (libsuitesparse-dev): CHOLMOD through Eigen's CholmodSupport.
option(LODE_WITH_CHOLMOD "Use CHOLMOD for the deformation solves when found" ON)
if(LODE_WITH_CHOLMOD)
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(CHOLMOD_LIBRARY cholmod)
  find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
  if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY AND SUITESPARSECONFIG_LIBRARY)
    message(STATUS "CHOLMOD: ${CHOLMOD_LIBRARY}")
    set(LODE_HAVE_CHOLMOD ON)
  else()
    message(STATUS "CHOLMOD not found: the deformation uses Eigen's SimplicialLDLT")
  endif()
endif()

set(LODE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual)

if(LODE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LODE_SANITIZE_THREAD)
  if(LODE_SANITIZE)
    message(FATAL_ERROR "LODE_SANITIZE and LODE_SANITIZE_THREAD cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# ---- kernels: hot, stateless code over flat buffers (no I/O, no JSON, no CLI) ----
file(GLOB_RECURSE LODE_KERNEL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/kernels/*.cpp)
add_library(lode_kernels STATIC ${LODE_KERNEL_SOURCES})
target_include_directories(lode_kernels PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(lode_kernels PUBLIC TBB::tbb embree $<BUILD_INTERFACE:Eigen3::Eigen>)
# OpenVDB stays private: its headers appear only in kernels/field translation units.
target_link_libraries(lode_kernels PRIVATE OpenVDB::openvdb)
target_compile_options(lode_kernels PRIVATE ${LODE_WARNINGS})
set_target_properties(lode_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(LODE_HAVE_CHOLMOD)
  target_compile_definitions(lode_kernels PRIVATE LODE_HAVE_CHOLMOD)
  target_include_directories(lode_kernels SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(lode_kernels PRIVATE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
endif()

# ---- engine: pipelines, readers and writers, the public API ----
file(GLOB_RECURSE LODE_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/engine/src/*.cpp ${PROJECT_SOURCE_DIR}/engine/io/*.cpp)
add_library(lode_engine STATIC ${LODE_ENGINE_SOURCES})
target_include_directories(lode_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                       PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(lode_engine PUBLIC lode_kernels
                      PRIVATE $<BUILD_INTERFACE:FastFloat::fast_float> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_options(lode_engine PRIVATE ${LODE_WARNINGS})
set_target_properties(lode_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The 3D view's assets (viewer/page.html, view.js, three.js from viewer/node_modules when present).
include(${PROJECT_SOURCE_DIR}/viewer/assets.cmake)

# ---- the `lode` command ----
file(GLOB LODE_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/engine/cli/*.cpp)
add_executable(lode ${LODE_CLI_SOURCES})
target_link_libraries(lode PRIVATE lode_engine CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(lode PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(lode PRIVATE ${LODE_WARNINGS})
if(LODE_SANITIZE_THREAD)
  target_sources(lode PRIVATE ${PROJECT_SOURCE_DIR}/tests/tsan/serial_tbb.cpp)  # why: that file's comment
endif()

# ---- installed as a CMake package: find_package(lode) + target_link_libraries(app lode::engine) ----
# The public interface is engine/include/lode (C++ headers and the C API lode.h). Kernel headers,
# Eigen, fast_float and nlohmann_json stay inside (build-tree only); the static libraries need
# TBB and Embree at link time, which lodeConfig.cmake finds.
add_library(lode::engine ALIAS lode_engine)
set_target_properties(lode_engine PROPERTIES EXPORT_NAME engine)
set_target_properties(lode_kernels PROPERTIES EXPORT_NAME kernels)
target_compile_features(lode_engine INTERFACE cxx_std_20)  # the public headers are C++20
install(TARGETS lode_kernels lode_engine EXPORT lodeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS lode RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/lode DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(LODE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lode)
install(EXPORT lodeTargets NAMESPACE lode:: DESTINATION ${LODE_CMAKE_DIR})
# Static libraries carry their private link dependencies: OpenVDB (kernels/field) too, when linked,
# found through the Find module Debian ships.
set(LODE_CONFIG_OPENVDB "")
if(TARGET OpenVDB::openvdb)
  foreach(dir ${CMAKE_MODULE_PATH})
    if(EXISTS ${dir}/FindOpenVDB.cmake)
      set(LODE_CONFIG_OPENVDB "set(_lode_module_path \"\${CMAKE_MODULE_PATH}\")
list(APPEND CMAKE_MODULE_PATH \"${dir}\")
find_dependency(OpenVDB)
set(CMAKE_MODULE_PATH \"\${_lode_module_path}\")
")
      break()
    endif()
  endforeach()
endif()
file(WRITE ${PROJECT_BINARY_DIR}/lodeConfig.cmake
"# lode: find_package(lode) gives lode::engine (the pipelines, io, batch runner and C API).
include(CMakeFindDependencyMacro)
find_dependency(TBB)
find_dependency(embree 3)
${LODE_CONFIG_OPENVDB}include(\"\${CMAKE_CURRENT_LIST_DIR}/lodeTargets.cmake\")
")
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lodeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lodeConfig.cmake ${PROJECT_BINARY_DIR}/lodeConfigVersion.cmake
        DESTINATION ${LODE_CMAKE_DIR})

# The Python module `lode` (python/, pybind11): on by default when pybind11 and a Python 3 with
# its headers are found; off under the sanitizers, whose instrumented extension a plain python3
# cannot load.
if(LODE_SANITIZE OR LODE_SANITIZE_THREAD)
  set(LODE_PYTHON_DEFAULT OFF)
else()
  find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
  find_package(pybind11 CONFIG QUIET)
  if(Python_FOUND AND pybind11_FOUND)
    set(LODE_PYTHON_DEFAULT ON)
  else()
    set(LODE_PYTHON_DEFAULT OFF)
    message(STATUS "Python module off: pybind11-dev or python3-dev not found")
  endif()
endif()
option(LODE_BUILD_PYTHON "Build the Python module (python/)" ${LODE_PYTHON_DEFAULT})
if(LODE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(LODE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(tests/python)
endif()
if(LODE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# libFuzzer harnesses (tests/fuzz/*_fuzz.cpp, one executable each). Never part of the normal
# build: scripts/fuzz.sh configures build/fuzz with clang 16, -DLODE_BUILD_FUZZERS=ON and the
# sanitizer flags (-fsanitize=fuzzer-no-link,address,undefined for every target).
if(LODE_BUILD_FUZZERS)
  file(GLOB LODE_FUZZ_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/fuzz/*_fuzz.cpp)
  foreach(fuzz_file ${LODE_FUZZ_FILES})
    get_filename_component(name ${fuzz_file} NAME_WE)
    add_executable(${name} ${fuzz_file})
    target_link_libraries(${name} PRIVATE lode_engine)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(${name} PRIVATE -Wall -Wextra -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
