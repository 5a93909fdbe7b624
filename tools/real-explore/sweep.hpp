#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "real-explore/bench.hpp"
#include "real-explore/cli.hpp"

namespace real::tool {

/// bench.json, the sweep a bench folder holds: canonicalBenchArguments() of it, so that
/// `--resume`, `--collect` and `--list-jobs` need nothing but the folder.
void writeSweepFile(const std::filesystem::path& bench_dir, const std::vector<std::string>& bench_args);
/// The arguments in `bench_dir`/bench.json; nullopt when there is none. Throws real::Error
/// naming the file when it cannot be read.
std::optional<std::vector<std::string>> readSweepFile(const std::filesystem::path& bench_dir);
/// The sweep `bench_dir`/bench.json describes, with out_dir = bench_dir. Throws real::Error
/// naming the file when it is absent or no longer valid (e.g. its scenario is gone).
BenchRequest savedSweep(const std::filesystem::path& bench_dir);

/// The canonical command line of a run ("real-explore run ...": command.txt's line).
std::string runCommandLine(const RunRequest& request);

/// Is `job`'s folder a finished run of the job's own command: a readable metrics.json whose
/// status is not "interrupted", and a command.txt with the job's command line?
bool jobDone(const BenchJob& job, const std::filesystem::path& bench_dir);

/// `bench`, whichever way it was asked for (docs/usage.md, "bench"):
///  - a sweep: checks the folder (a non-empty --out needs --force), saves bench.json, runs
///    every job as a child `executable run ... --quiet` at most `jobs` at a time, then writes
///    results.csv, table.md and ape.png. SIGINT or SIGTERM stops it cleanly: no new run starts,
///    the running ones are told and waited for, and the files list every run (interrupted,
///    not run) before it exits with 128 + the signal;
///  - `--resume DIR`: the same for DIR's saved sweep, skipping the jobs already done;
///  - `--list-jobs`: saves bench.json and prints one self-contained `run` command per job (with
///    `--resume`, per job not done) instead of running anything;
///  - `--collect DIR`: results.csv, table.md and ape.png from DIR's run folders.
/// Returns 0, 2 for bad input (or when every run rejected its input: the first run's message
/// is printed), or 128 + signal.
int runBench(const BenchRequest& bench, const std::string& executable, std::ostream& out, std::ostream& err,
             bool out_is_terminal);

}  // namespace real::tool
