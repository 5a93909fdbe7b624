# Warnings for real's own targets only; consumers' flags are never touched.
#
# With REAL_WARNINGS_AS_ERRORS (CI) every warning is an error except GCC's
# flow-based warnings (-Wmaybe-uninitialized, -Warray-bounds, -Wstringop-overflow,
# -Wstringop-overread): they are computed after inlining, so they fire inside
# libstdc++'s own headers (std::regex pulled in by sdformat/ignition-math,
# std::function, std::vector) at -O2 and especially under -fsanitize=address,
# where our code has no say (CI failed on -Wmaybe-uninitialized in std::regex).
# They stay visible as warnings.
function(real_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(REAL_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
      if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
        target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized -Wno-error=array-bounds
                                                 -Wno-error=stringop-overflow -Wno-error=stringop-overread)
      endif()
    endif()
  endif()
endfunction()
