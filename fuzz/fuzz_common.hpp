#pragma once
// What every fuzz target shares: how a finding is reported. A target catches real::Error (the
// library's answer to bad input) and nothing else; a broken property calls fail(), which
// aborts so that libFuzzer saves the input as a crash.

#include <cstdio>
#include <cstdlib>
#include <string>

namespace real::fuzz {

[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what.c_str());
  std::abort();
}

inline void check(bool ok, const std::string& what) {
  if (!ok) fail(what);
}

}  // namespace real::fuzz
