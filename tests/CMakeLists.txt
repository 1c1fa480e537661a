find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per folder under tests/ (tests/<concept>/*.cpp → test_<concept>).
# Tests that run the real binary get its path as TRAJOPT_EXE, the source tree as TRAJOPT_SOURCE_DIR.
file(GLOB TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${TEST_DIRS})
  get_filename_component(name ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND NOT name STREQUAL "benchmarks" AND NOT name STREQUAL "fuzz")
    file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(sources)
      add_executable(test_${name} ${sources})
      target_link_libraries(test_${name} PRIVATE trajopt_lib trajopt_warnings GTest::gtest_main GTest::gmock)
      target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(test_${name} PRIVATE
        TRAJOPT_EXE="$<TARGET_FILE:trajopt>" TRAJOPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
      add_dependencies(test_${name} trajopt)
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
    endif()
  endif()
endforeach()

# Labels of single discovered tests (e.g. slow_under_sanitizer): ctest reads this file after the
# files gtest_discover_tests writes above, so the tests it names exist by then.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/test_labels.cmake)

# Fuzzing reproducers as regression tests; the libFuzzer targets (clang, TRAJOPT_FUZZ).
add_subdirectory(fuzz)

# Benchmarks (Google Benchmark): every tests/benchmarks/<name>.cpp is one program bench_<name>.
# They are measurements, not tests: ctest does not run them (docs/performance.md).
if(TRAJOPT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/*.cpp)
  foreach(src ${BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(bench_${name} ${src})
    target_link_libraries(bench_${name} PRIVATE trajopt_lib trajopt_warnings benchmark::benchmark)
    target_compile_definitions(bench_${name} PRIVATE TRAJOPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()

# `trajopt sweep` under mpirun: against the MPI twin of the binary (app/), when MPI is found.
if(TARGET test_sweep)
  set(_mpi_exe "")
  if(TRAJOPT_MPI)
    set(_mpi_exe trajopt)
  elseif(TARGET trajopt_mpi_test)
    set(_mpi_exe trajopt_mpi_test)
  endif()
  if(_mpi_exe)
    target_compile_definitions(test_sweep PRIVATE TRAJOPT_MPI_EXE="$<TARGET_FILE:${_mpi_exe}>"
                                                  TRAJOPT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    add_dependencies(test_sweep ${_mpi_exe})
  endif()
endif()
