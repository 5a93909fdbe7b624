// real-explore: run, see and measure an exploration from the command line (docs/usage.md).
#include <unistd.h>

#include <iostream>
#include <string>
#include <vector>

#include "real-explore/app.hpp"
#include "real-explore/run_one.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);
  return real::tool::runApp(args, &real::tool::runOne, std::cout, std::cerr, isatty(STDOUT_FILENO) == 1);
}
