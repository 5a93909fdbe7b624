# Examples, each built against the build tree's real::real and run as a test.
function(real_add_example name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE real::real)
  real_set_warnings(${name})
  if(REAL_BUILD_TESTS)
    add_test(NAME examples.${name} COMMAND ${name})
  endif()
endfunction()

real_add_example(real_summary)
real_add_example(peacock_summary)
real_add_example(embed_minimal)
