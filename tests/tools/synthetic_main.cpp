// real-explore with the synthetic loop of synthetic_run.hpp, for end-to-end tests.
#include <unistd.h>

#include <iostream>

#include "real-explore/app.hpp"
#include "synthetic_run.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);
  return real::tool::runApp(args, &real::tool::test::syntheticRun, std::cout, std::cerr,
                            isatty(STDOUT_FILENO) == 1);
}
