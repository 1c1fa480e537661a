# ctest labels of single tests (read by ctest, tests/CMakeLists.txt). A name that matches no test
# is ignored by ctest: scripts/test-sanitize checks that every name below labels a test.

# Correct under AddressSanitizer + UndefinedBehaviorSanitizer but too slow there to be worth the
# run; scripts/test-sanitize leaves them out (docs/verification.md "Sanitizers" gives the times).
set(TRAJOPT_SLOW_UNDER_SANITIZER
)
if(TRAJOPT_SLOW_UNDER_SANITIZER)
  set_tests_properties(${TRAJOPT_SLOW_UNDER_SANITIZER} PROPERTIES LABELS slow_under_sanitizer)
endif()
