cmake_minimum_required(VERSION 3.25)
project(wristcompass VERSION 0.1.0 LANGUAGES C CXX)

# One library, libwristcompass, built from one static component per concern
# (src/<concern>/). Each folder's CMakeLists.txt calls wc_component() for its
# sources and wc_test() for the GoogleTest file(s) beside them. Tests link only
# the components they need, so a change to geometry never recompiles libtorch
# users. Front ends (tools/, bench/, python/) link the shared library.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Imported targets found in a concern's folder must be visible to the shared library.
set(CMAKE_FIND_PACKAGE_TARGETS_GLOBAL ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
# The instruction set our own code is compiled for (XNNPACK, OpenCV, OpenBLAS
# and libtorch pick their kernels at run time whatever this says):
#   x86-64-v3 (the default on x86-64): AVX2 and FMA, every x86 CPU since 2013-15
#     (Haswell, Zen); the floats of our own code (the GRU, training) are the
#     same on all of them, AVX-512 ones included. The programs refuse, in one
#     line, a CPU without AVX2 and FMA.
#   portable: the compiler's baseline (SSE2); runs anywhere, our GRU 3x slower.
#   native: tuned for the building machine; may not start on another CPU, and
#     its floats differ from the others' in the last digits.
#   any other value is passed as -march.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(_wc_default_arch x86-64-v3)
else()
  set(_wc_default_arch portable)
endif()
set(WC_ARCH ${_wc_default_arch} CACHE STRING "-march for our code: x86-64-v3 (default), portable, native, ...")
if(NOT WC_ARCH STREQUAL "portable")
  add_compile_options(-march=${WC_ARCH})
endif()
message(STATUS "WristCompass: WC_ARCH=${WC_ARCH}")
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)

# Sanitizers for every target of this build folder (scripts/test_sanitized:
# WC_SANITIZE=address,undefined). Any report aborts the test that made it.
set(WC_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
if(WC_SANITIZE)
  add_compile_options(-fsanitize=${WC_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${WC_SANITIZE})
endif()
# libFuzzer targets in fuzz/ (scripts/fuzz; needs clang): every component is
# built with coverage instrumentation, address and undefined sanitizers. The
# tests of that build link the sanitizers' runtime, whose coverage hooks do
# nothing outside a fuzzer: scripts/test_sanitized runs them there.
option(WC_FUZZ "Build the libFuzzer targets of fuzz/ (clang only)" OFF)
if(WC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "WC_FUZZ needs clang (CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
enable_testing()
include(GoogleTest)

set_property(GLOBAL PROPERTY WC_COMPONENTS "")

# wc_component(NAME SOURCES a.cc b.cc DEPS other_component lib...)
function(wc_component name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_library(wc_${name} STATIC ${A_SOURCES})
  target_include_directories(wc_${name}
    PUBLIC ${PROJECT_SOURCE_DIR}/include
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(wc_${name} PUBLIC Eigen3::Eigen ${A_DEPS})
  set_property(GLOBAL APPEND PROPERTY WC_COMPONENTS wc_${name})
endfunction()

# wc_test(NAME SOURCES x_test.cc DEPS wc_component... [LABELS ...] [SLOW_CASES regex]
#         [PROPERTIES ...])
# CTest labels, one meaning each:
#   real-data  reads ../shared/data (skips without it; .ci/run makes a skip fail)
#   external   runs an outside program: COLMAP, Slurm, Chromium, Python, a compiler
#   slow       a case over 15 s in a Release build on 2 cores, or over 30 s under
#              the sanitizers (SLOW_CASES labels such cases of a test program)
# scripts/test runs every test; scripts/test_sanitized leaves out external and
# slow (ASan cannot see into outside programs) unless given --all.
function(wc_test name)
  cmake_parse_arguments(A "" "SLOW_CASES" "SOURCES;DEPS;PROPERTIES;LABELS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    WC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${A_PROPERTIES})
  if(A_LABELS OR A_SLOW_CASES)
    # Run by CTest after the discovered tests are defined (their names are in
    # ${name}_TESTS): gtest_discover_tests' PROPERTIES cannot carry a list.
    # The cases matching SLOW_CASES (a regex) get the label slow as well.
    set(_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    set(_slow "${A_LABELS};slow")
    list(REMOVE_ITEM _slow "")
    file(WRITE ${_file} "foreach(_t IN LISTS ${name}_TESTS)\n"
         "  if(NOT \"${A_SLOW_CASES}\" STREQUAL \"\" AND _t MATCHES \"${A_SLOW_CASES}\")\n"
         "    set_tests_properties(\"\${_t}\" PROPERTIES LABELS \"${_slow}\")\n"
         "  elseif(NOT \"${A_LABELS}\" STREQUAL \"\")\n"
         "    set_tests_properties(\"\${_t}\" PROPERTIES LABELS \"${A_LABELS}\")\n"
         "  endif()\n"
         "endforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_file})
  endif()
endfunction()

wc_component(version SOURCES src/version.cc)
if(WC_ARCH STREQUAL "portable")
  set(WC_BUILD_ARCH "portable")
else()
  set(WC_BUILD_ARCH "-march=${WC_ARCH}")
endif()
# version.cc checks the CPU before any tuned code runs: it is compiled for the
# baseline whatever WC_ARCH says.
set(_wc_needs_avx2 0)
if(WC_ARCH MATCHES "^x86-64-v[34]$")
  set(_wc_needs_avx2 1)
endif()
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(src/version.cc PROPERTIES COMPILE_OPTIONS -march=x86-64)
endif()
target_compile_definitions(wc_version PRIVATE WC_VERSION="${PROJECT_VERSION}"
                           WC_BUILD_ARCH="${WC_BUILD_ARCH}" WC_NEEDS_AVX2=${_wc_needs_avx2})

# Concerns, in dependency order. A folder that does not exist yet is skipped.
foreach(concern geometry data features sim model eval formats vision motion label pipeline report batch)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${concern}/CMakeLists.txt)
    add_subdirectory(src/${concern})
  endif()
endforeach()

get_property(_components GLOBAL PROPERTY WC_COMPONENTS)
file(WRITE ${CMAKE_BINARY_DIR}/wc_empty.cc "// libwristcompass is the union of its components.\n")
add_library(wristcompass SHARED ${CMAKE_BINARY_DIR}/wc_empty.cc)
target_include_directories(wristcompass PUBLIC ${PROJECT_SOURCE_DIR}/include)
# Every object of every component goes into the shared library (whole-archive);
# listing the components again afterwards brings their own dependencies.
set(_whole "")
foreach(c ${_components})
  list(APPEND _whole "$<TARGET_FILE:${c}>")
endforeach()
target_link_libraries(wristcompass
  PRIVATE -Wl,--whole-archive ${_whole} -Wl,--no-whole-archive
  PUBLIC ${_components})
add_dependencies(wristcompass ${_components})

# A sanitized extension module cannot load into an uninstrumented python: the
# instrumented builds (scripts/build_sanitized) have the CLI, the tests and,
# with WC_FUZZ, the fuzz targets.
set(_fronts tools/wristcompass bench python)
if(WC_FUZZ)
  set(_fronts tools/wristcompass fuzz)
elseif(WC_SANITIZE)
  set(_fronts tools/wristcompass)
endif()
foreach(front ${_fronts})
  if(EXISTS ${PROJECT_SOURCE_DIR}/${front}/CMakeLists.txt)
    add_subdirectory(${front})
  endif()
endforeach()

include(cmake/install.cmake)
# An outside program built against the installed package (CMake and pkg-config);
# not in sanitized builds, whose library only loads into instrumented programs.
if(NOT WC_SANITIZE AND NOT WC_FUZZ)
  add_test(NAME install_consumer
    COMMAND bash ${PROJECT_SOURCE_DIR}/examples/consumer/test_install.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 300 LABELS external)
  # The README's demo on its real clip: the error must be a small share of a
  # constant rotation's (eval's table: "median over frames  MODEL  CONSTANT").
  add_test(NAME demo COMMAND bash -c "bash '${PROJECT_SOURCE_DIR}/scripts/demo' && /usr/bin/python3 -c 'import json, sys; e = json.load(open(sys.argv[1])); print(e[\"median_deg\"], e[\"constant_median_deg\"]); sys.exit(e[\"median_deg\"] >= 0.3 * e[\"constant_median_deg\"])' '${CMAKE_BINARY_DIR}/demo/eval.json'")
  set_tests_properties(demo PROPERTIES TIMEOUT 300 LABELS real-data
    ENVIRONMENT "WC_BUILD_DIR=${CMAKE_BINARY_DIR};WC_DEMO_DIR=${CMAKE_BINARY_DIR}/demo;WC_DEMO_NO_BUILD=1")
  # docs/cli.md against every subcommand's --help, and the docs' links.
  add_test(NAME check_docs COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_docs)
  set_tests_properties(check_docs PROPERTIES ENVIRONMENT WC_BUILD_DIR=${CMAKE_BINARY_DIR} TIMEOUT 120)
endif()
