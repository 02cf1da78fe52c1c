cmake_minimum_required(VERSION 3.18...3.31)
project(quatkit LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)  # kernels are worthless unoptimised
endif()

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG REQUIRED)

# GLM is header-only and never committed: Debian's libglm-dev (0.9.9.8) or any GLM
# install provides glmConfig.cmake; machines with internet fall back to the release.
find_package(glm CONFIG QUIET)
if(NOT TARGET glm::glm)
  include(FetchContent)
  # SOURCE_SUBDIR names no CMakeLists: only the headers are wanted, not GLM's own targets.
  FetchContent_Declare(glm
    URL https://github.com/g-truc/glm/archive/refs/tags/1.0.1.tar.gz
    SOURCE_SUBDIR headers-only)
  FetchContent_MakeAvailable(glm)
  add_library(glm_headers INTERFACE)
  target_include_directories(glm_headers SYSTEM INTERFACE ${glm_SOURCE_DIR})
  add_library(glm::glm ALIAS glm_headers)
endif()

# The registration table: a translation unit per family, cpp/register/<family>.cpp, each
# defining add_<family>_rows (register/rows.hpp); module.cpp calls every one listed in the
# generated register_families.inc. Families compile in parallel, and a change to one
# recompiles only it.
file(GLOB QUATKIT_FAMILY_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/register/*.cpp)
list(SORT QUATKIT_FAMILY_SOURCES)
set(QUATKIT_FAMILY_LINES "")
foreach(source IN LISTS QUATKIT_FAMILY_SOURCES)
  get_filename_component(family ${source} NAME_WE)
  string(APPEND QUATKIT_FAMILY_LINES "QK_FAMILY(${family})\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/register_families.inc CONTENT "${QUATKIT_FAMILY_LINES}")
pybind11_add_module(_core MODULE cpp/module.cpp ${QUATKIT_FAMILY_SOURCES})
target_include_directories(_core PRIVATE cpp ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(_core PRIVATE glm::glm Python::NumPy)
target_compile_definitions(_core PRIVATE
  # Built against numpy 2 headers but loadable by every numpy from 1.23 on (pyproject).
  NPY_TARGET_VERSION=NPY_1_23_API_VERSION
  NPY_NO_DEPRECATED_API=NPY_1_23_API_VERSION)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # No -ffast-math: kernels rely on IEEE NaN/inf and on the floating-point flags numpy reads.
  # -ffp-contract=off: no FMA contraction, so scalar and vector code round alike and
  # results do not depend on the thread count or on which elements a vector loop takes.
  # -fno-math-errno: sqrt and friends become instructions, not libm calls.
  target_compile_options(_core PRIVATE -Wall -Wextra -fno-math-errno -ffp-contract=off)
endif()

# glibc's vector math library (cpp/quatkit/vector_math.hpp); absent elsewhere, and then unused.
find_library(LIBMVEC mvec)
if(LIBMVEC)
  target_link_libraries(_core PRIVATE ${LIBMVEC})
  # Keep sin(x) and cos(x) apart: fused into sincos they have no vector variant.
  target_compile_options(_core PRIVATE -fno-builtin-sin -fno-builtin-cos -fno-builtin-sinf -fno-builtin-cosf)
else()
  target_compile_definitions(_core PRIVATE QUATKIT_NO_LIBMVEC)
endif()

# AddressSanitizer and UBSan, for scripts/sanitize.sh (CI's memory-safety job), never a release.
option(QUATKIT_SANITIZE "Build the extension with -fsanitize=address,undefined" OFF)
if(QUATKIT_SANITIZE)
  # The first report aborts the run (no recovering past UB); frame pointers and line tables
  # (-g1: functions, files and lines, what a report's stack shows; no variable locations,
  # whose tracking through the large fast-path kernels costs most of the compile) for its stack.
  target_compile_options(_core PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  # The runtimes are linked in; CPython is not instrumented, so the script preloads them.
  target_link_options(_core PRIVATE -fsanitize=address,undefined)
endif()

# A build whose fast loops have only the AVX2 and baseline clones: on a machine with
# AVX-512 (this project's CI) the AVX2 code is otherwise never run (scripts/avx2.sh).
option(QUATKIT_NO_AVX512 "Leave the AVX-512 clone out of the fast loops" OFF)
if(QUATKIT_NO_AVX512)
  target_compile_definitions(_core PRIVATE QUATKIT_NO_AVX512)
endif()

# Every header in cpp/ compiles alone: one generated translation unit per header, holding
# `#include "<header>"` and nothing else (tests/internals/test_headers.py checks the
# same with the compiler directly). Cheap: no template is instantiated. Developer builds
# only; a wheel, sanitized or AVX2-only build leaves it out.
if(SKBUILD OR QUATKIT_SANITIZE OR QUATKIT_NO_AVX512)
  set(QUATKIT_HEADER_CHECK_DEFAULT OFF)
else()
  set(QUATKIT_HEADER_CHECK_DEFAULT ON)
endif()
option(QUATKIT_HEADER_CHECK "Compile every header in cpp/ alone (target header_check)" ${QUATKIT_HEADER_CHECK_DEFAULT})
if(QUATKIT_HEADER_CHECK)
  file(GLOB_RECURSE QUATKIT_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}/cpp ${CMAKE_SOURCE_DIR}/cpp/*.hpp)
  set(QUATKIT_HEADER_UNITS)
  foreach(header IN LISTS QUATKIT_HEADERS)
    string(MAKE_C_IDENTIFIER ${header} unit)
    set(unit_file ${CMAKE_BINARY_DIR}/header_check/${unit}.cpp)
    file(CONFIGURE OUTPUT ${unit_file} CONTENT "#include \"${header}\"\n")
    list(APPEND QUATKIT_HEADER_UNITS ${unit_file})
  endforeach()
  add_library(header_check OBJECT ${QUATKIT_HEADER_UNITS})
  target_include_directories(header_check PRIVATE cpp)
  target_link_libraries(header_check PRIVATE glm::glm Python::Module Python::NumPy)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(header_check PRIVATE -Wall -Wextra)
  endif()
endif()

# A sanitized or AVX2-only build installs (into the script's temporary prefix) instead of
# overwriting the dev build.
if(SKBUILD OR QUATKIT_SANITIZE OR QUATKIT_NO_AVX512)
  install(TARGETS _core LIBRARY DESTINATION quatkit)
else()
  # Developer build: put the extension beside the façade so PYTHONPATH=python works.
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_SOURCE_DIR}/python/quatkit)
endif()
