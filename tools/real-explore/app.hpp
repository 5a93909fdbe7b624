#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "real-explore/run_one.hpp"

namespace real::tool {

/// The whole of real-explore behind main(): parses `args` (args[0] = program), runs `run` with
/// `run_one` or `bench` (child processes of /proc/self/exe), writes the outputs and returns
/// the exit status (report.hpp: 0, 2, 3, 4; 1 for an internal failure). Progress and summaries
/// go to `out` (a live line when `out_is_terminal`), messages to `err`.
int runApp(const std::vector<std::string>& args, const RunOneFn& run_one, std::ostream& out,
           std::ostream& err, bool out_is_terminal);

/// `run` for an already parsed request.
int runCommand(const RunRequest& request, const RunOneFn& run_one, std::ostream& out, std::ostream& err,
               bool out_is_terminal);

}  // namespace real::tool
