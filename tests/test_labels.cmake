# ctest labels of single tests (read by ctest, tests/CMakeLists.txt). A name that matches no test
# is ignored by ctest: scripts/test-sanitize checks that every name below labels a test.

# Correct under AddressSanitizer + UndefinedBehaviorSanitizer but too slow there to be worth the
# run; scripts/test-sanitize leaves them out (docs/verification.md "Sanitizers" gives the times).
set(TRAJOPT_SLOW_UNDER_SANITIZER
  # asserts that a run shorter than the progress interval prints no progress line: under the
  # sanitizers its two hops take longer than that interval
  Cli.ShortRunsPrintNoProgressLines
)
if(TRAJOPT_SLOW_UNDER_SANITIZER)
  set_tests_properties(${TRAJOPT_SLOW_UNDER_SANITIZER} PROPERTIES LABELS slow_under_sanitizer)
endif()

# Under the sanitizers, the mpirun test checks memory errors and undefined behaviour but not
# leaks: Open MPI's own allocations (libmpi, libopen-pal and their dlopen'd components) are never
# freed at MPI_Finalize, and those stacks cannot be suppressed by module name.
set_tests_properties(Sweep.MpirunOnTwoRanksGivesTheSingleProcessCasesCsv PROPERTIES
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1")
