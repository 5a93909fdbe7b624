#include "real-explore/app.hpp"

#include <csignal>
#include <cstring>
#include <filesystem>

#include "real-explore/output_folder.hpp"
#include "real-explore/process.hpp"
#include "real-explore/replay_page.hpp"
#include "real-explore/report.hpp"
#include "real-explore/scenario_request.hpp"
#include "real-explore/signals.hpp"
#include "real-explore/sweep.hpp"
#include "real/core/error.hpp"

namespace real::tool {
namespace {

namespace fs = std::filesystem;

std::string firstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

/// Refuses an --out that would lose or mix something (docs/usage.md, "Output folders"), and one
/// that cannot be written, before any simulation.
void checkRunFolder(const RunRequest& r, const std::string& command) {
  const fs::path dir = r.out_dir;
  refuseSystemFolder("--out", dir);
  std::error_code ec;
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec) && !r.force) {
    const auto previous = readText(dir / "command.txt");
    if (!previous) {
      throw Error("--out '" + r.out_dir + "' is not empty and holds no run of real-explore (found " +
                  describeContents(dir) +
                  "): choose another folder, or add --force to write into it (files of a run's names are "
                  "replaced, others kept)");
    }
    if (firstLine(*previous) != command) {
      throw Error("--out '" + r.out_dir + "' holds a run of another command (its command.txt: " + firstLine(*previous) +
                  "): choose another folder, or add --force to replace it");
    }
  }
  requireWritable("--out", dir);
}

}  // namespace

int runCommand(const RunRequest& asked, const RunOneFn& run_one, std::ostream& out, std::ostream& err,
               bool out_is_terminal) {
  // From the start: a signal during the checks is kept, and the loop then stops at its first
  // step and writes an interrupted run (rather than the process ending with nothing).
  const InterruptCatcher catcher;
  RunRequest request = asked;
  std::string command;
  try {
    if (!request.v_max) request.v_max = plannerOptions(request, resolveScenario(request)).explorer.v_max;
    if (request.out_dir.empty()) request.out_dir = defaultRunDir(request);
    std::vector<std::string> words{"real-explore"};
    const std::vector<std::string> args = canonicalRunArguments(request);
    words.insert(words.end(), args.begin(), args.end());
    command = shellJoin(words);
    checkRunFolder(request, command);
  } catch (const Error& e) {
    err << "real-explore: " << e.what() << '\n';
    return kExitBadInput;
  }
  const auto mode = request.quiet        ? ProgressPrinter::Mode::Quiet
                    : out_is_terminal ? ProgressPrinter::Mode::Live
                                        : ProgressPrinter::Mode::Summary;
  if (request.replay) {
    try {
      checkReplayAssets();  // before the run, not after it
    } catch (const Error& e) {
      err << "real-explore: " << e.what() << '\n';
      return kExitBadInput;
    }
  }
  ProgressPrinter printer(out, mode);
  sim::RunRecord record;
  try {  // the loop polls interruptSignal() and ends as "interrupted"
    record = run_one(request, [&printer](const Progress& p) { printer.update(p); });
  } catch (const Error& e) {
    err << "real-explore: " << e.what() << '\n';
    return kExitBadInput;
  }
  try {
    writeRunOutputs(record, request.out_dir, command);
  } catch (const Error& e) {
    err << "real-explore: " << e.what() << '\n';
    return kExitBadInput;
  }
  printer.finish(record, request.out_dir);
  if (record.outcome == sim::RunRecord::Outcome::Interrupted) {
    const int sig = interruptSignal() != 0 ? interruptSignal() : SIGINT;
    err << "real-explore: interrupted by " << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << " at t = " << record.sim_time_s
        << " s simulated; what it had is in '" << request.out_dir << "' (status interrupted)\n";
    return kExitInterrupted + sig;
  }
  return exitStatus(record.outcome);
}

int runApp(const std::vector<std::string>& args, const RunOneFn& run_one, std::ostream& out,
           std::ostream& err, bool out_is_terminal) {
  try {
    CommandLine cl;
    try {
      cl = parseCommandLine(args);
    } catch (const Error& e) {
      err << "real-explore: " << e.what() << "\n(see real-explore run --help, real-explore bench --help)\n";
      return kExitBadInput;
    }
    switch (cl.kind) {
      case CommandLine::Kind::Help: out << cl.help; return kExitComplete;
      case CommandLine::Kind::Run: return runCommand(cl.run, run_one, out, err, out_is_terminal);
      case CommandLine::Kind::Bench: return runBench(cl.bench, selfExecutable(), out, err, out_is_terminal);
    }
  } catch (const std::exception& e) {
    err << "real-explore: internal error: " << e.what() << '\n';
  }
  return kExitInternal;
}

}  // namespace real::tool
