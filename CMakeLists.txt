cmake_minimum_required(VERSION 3.25)
project(trajopt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TRAJOPT_WERROR "Treat warnings as errors in project code" ON)
option(TRAJOPT_BUILD_TESTS "Build the test suite" ON)
option(TRAJOPT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# No fused multiply-add contraction: a function compiled for a wider instruction set
# (core/vector_isa.hpp) then gives the same bits as its baseline variant.
add_compile_options(-ffp-contract=off)
option(TRAJOPT_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(TRAJOPT_SANITIZE)
  # float-cast-overflow (a NaN or out-of-range double converted to an integer) is not part of
  # GCC's "undefined" group.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
option(TRAJOPT_MPI "trajopt sweep splits its cases over MPI ranks (Open MPI); default: MPI-free" OFF)

# ---- dependencies: Debian packages only (scripts/setup installs them) ----
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Threads REQUIRED)
if(TRAJOPT_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
elseif(TRAJOPT_BUILD_TESTS)
  find_package(MPI QUIET COMPONENTS CXX)  # only for the mpirun test's twin binary (app/)
endif()
# SuiteSparse (SPQR + CHOLMOD) for the sparse least-squares fits of lib/fit. Debian's
# libsuitesparse-dev 5.x ships no CMake config for them, so find the headers and libraries.
find_path(SUITESPARSE_INCLUDE_DIR SuiteSparseQR.hpp PATH_SUFFIXES suitesparse REQUIRED)
find_library(SPQR_LIBRARY spqr REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

# Warnings for the project's own code only (dependencies are SYSTEM includes).
add_library(trajopt_warnings INTERFACE)
target_compile_options(trajopt_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(TRAJOPT_WERROR)
  target_compile_options(trajopt_warnings INTERFACE -Werror)
endif()

# ---- the library: one folder per concept under lib/, included as "concept/header.hpp" ----
file(GLOB_RECURSE TRAJOPT_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/*.cpp)
add_library(trajopt_lib STATIC ${TRAJOPT_LIB_SOURCES})
# The Taylor recurrences are short convolutions whose loop overhead dominates at orders 10-30:
# unrolling is 9-13 % faster there (bench: order-20 V2 expansion 8.7 -> 7.5 us), with the same
# results bit for bit (no reassociation).
set_source_files_properties(${CMAKE_SOURCE_DIR}/lib/integrators/taylor/taylor_tape.cpp PROPERTIES COMPILE_OPTIONS -funroll-loops)
target_include_directories(trajopt_lib PUBLIC ${CMAKE_SOURCE_DIR}/lib)
target_include_directories(trajopt_lib SYSTEM PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_compile_definitions(trajopt_lib PUBLIC TRAJOPT_VERSION="${PROJECT_VERSION}")
target_link_libraries(trajopt_lib
  PUBLIC Eigen3::Eigen fmt::fmt Threads::Threads ${CMAKE_DL_LIBS}
  PRIVATE trajopt_warnings yaml-cpp PkgConfig::INIH NLopt::nlopt PkgConfig::IPOPT
          ${SPQR_LIBRARY} ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

add_subdirectory(app)

if(TRAJOPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
