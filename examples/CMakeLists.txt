# Examples, each built against the build tree's real::real and run as a test.
add_executable(real_summary real_summary.cpp)
target_link_libraries(real_summary PRIVATE real::real)
real_set_warnings(real_summary)
if(REAL_BUILD_TESTS)
  add_test(NAME examples.real_summary COMMAND real_summary)
endif()
