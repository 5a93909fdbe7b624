// `real-explore bench`: a sweep run here, resumed, handed to another engine, or collected.
#include "real-explore/sweep.hpp"

#include <algorithm>
#include <csignal>
#include <fstream>

#include <nlohmann/json.hpp>

#include "real-explore/output_folder.hpp"
#include "real-explore/pictures.hpp"
#include "real-explore/process.hpp"
#include "real-explore/report.hpp"
#include "real-explore/scenario_request.hpp"
#include "real-explore/signals.hpp"
#include "real/core/error.hpp"

namespace real::tool {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSweepFile = "bench.json";

std::string signalName(int sig) { return sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : std::to_string(sig); }

/// The `run` arguments of a job: self-contained (absolute paths), silent.
std::vector<std::string> jobArguments(const BenchJob& job, bool force) {
  RunRequest r = job.request;
  r.quiet = true;
  r.force = force;
  return toRunArguments(r);
}

std::size_t countDone(const std::vector<BenchJob>& jobs, const fs::path& dir) {
  return static_cast<std::size_t>(
      std::count_if(jobs.begin(), jobs.end(), [&dir](const BenchJob& j) { return jobDone(j, dir); }));
}

/// Refuses a bench --out that would mix or lose something, before any run (docs/usage.md,
/// "Output folders").
void checkBenchFolder(const BenchRequest& b, const std::vector<std::string>& args, const std::vector<BenchJob>& jobs) {
  const fs::path dir = b.out_dir;
  refuseSystemFolder("--out", dir);
  std::error_code ec;
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
    const auto saved = readSweepFile(dir);
    const bool same = saved && *saved == args;
    if (!(same && b.list_jobs) && !b.force) {
      if (same) {
        throw Error("--out '" + dir.string() + "' holds this sweep already (" + std::to_string(countDone(jobs, dir)) +
                    " of " + std::to_string(jobs.size()) + " runs done): 'real-explore bench --resume " +
                    dir.string() + "' finishes it, --force runs every run again");
      }
      if (saved) {
        std::vector<std::string> words{"real-explore"};
        words.insert(words.end(), saved->begin(), saved->end());
        throw Error("--out '" + dir.string() + "' holds another sweep (its bench.json: " + shellJoin(words) +
                    "): choose another --out, or add --force to write this one into it");
      }
      throw Error("--out '" + dir.string() + "' is not empty and holds no sweep of real-explore (found " +
                  describeContents(dir) + "): choose another --out, or add --force to write into it");
    }
  }
  requireWritable("--out", dir);
}

void writeSweepOutputs(const std::vector<BenchRow>& rows, const BenchRequest& b) {
  const fs::path dir = b.out_dir;
  writeAtomically(dir / "results.csv", [&rows](const fs::path& f) { writeResultsCsv(f, rows); });
  writeTextAtomically(dir / "table.md", tableMarkdown(rows, b.planners, b.v_max_list, b.runs));
  writeAtomically(dir / "ape.png", [&](const fs::path& f) { writePng(drawBenchApe(rows, b.planners, b.v_max_list, dir), f); });
}

/// "N runs, k complete, f failed[, m interrupted, n not run]"
std::string tally(const std::vector<BenchRow>& rows) {
  std::size_t ok = 0, failed = 0, interrupted = 0, not_run = 0;
  for (const BenchRow& r : rows) {
    if (r.succeeded()) {
      ++ok;
    } else if (r.metrics.status == "interrupted") {
      ++interrupted;
    } else if (r.metrics.status == "not run") {
      ++not_run;
    } else {
      ++failed;
    }
  }
  std::string text = std::to_string(rows.size()) + " runs, " + std::to_string(ok) + " complete, " +
                     std::to_string(failed) + " failed";
  if (interrupted + not_run > 0) {
    text += ", " + std::to_string(interrupted) + " interrupted, " + std::to_string(not_run) + " not run";
  }
  return text;
}

/// The row of a job whose folder is all there is: its metrics.json (the exit status its status
/// implies), else "error" when the folder exists and "not run" when it does not.
BenchRow rowFromFolder(const BenchJob& job, const fs::path& dir) {
  BenchRow row = benchRow(job, std::nullopt, dir);
  if (row.has_metrics) {
    row.exit_status = exitStatusOf(row.metrics.status);
  } else if (fs::exists(dir / job.run_dir)) {
    row.metrics.status = "error";
  }
  return row;
}

int collect(const BenchRequest& b, const std::vector<BenchJob>& jobs, std::ostream& out) {
  std::vector<BenchRow> rows;
  for (const BenchJob& job : jobs) rows.push_back(rowFromFolder(job, b.out_dir));
  writeSweepOutputs(rows, b);
  if (!b.quiet) out << "bench: collected " << tally(rows) << " -> " << (fs::path(b.out_dir) / "table.md").string() << '\n';
  return kExitComplete;
}

}  // namespace

void writeSweepFile(const fs::path& bench_dir, const std::vector<std::string>& bench_args) {
  std::vector<std::string> words{"real-explore"};
  words.insert(words.end(), bench_args.begin(), bench_args.end());
  const nlohmann::ordered_json j{{"command", shellJoin(words)}, {"args", bench_args}};
  writeTextAtomically(bench_dir / kSweepFile, j.dump(2) + "\n");
}

std::optional<std::vector<std::string>> readSweepFile(const fs::path& bench_dir) {
  const fs::path file = bench_dir / kSweepFile;
  if (!fs::exists(file)) return std::nullopt;
  const auto text = readText(file);
  if (!text) throw Error("cannot read '" + file.string() + "'");
  try {
    return nlohmann::json::parse(*text).at("args").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error("'" + file.string() + "' is not a sweep file of real-explore: " + e.what());
  }
}

BenchRequest savedSweep(const fs::path& bench_dir) {
  const auto args = readSweepFile(bench_dir);
  const fs::path file = bench_dir / kSweepFile;
  if (!args) throw Error("'" + bench_dir.string() + "' holds no " + kSweepFile + ": it is no sweep folder of real-explore");
  std::vector<std::string> words{"real-explore"};
  words.insert(words.end(), args->begin(), args->end());
  CommandLine cl;
  try {
    cl = parseCommandLine(words);
  } catch (const Error& e) {
    throw Error("'" + file.string() + "': " + e.what());
  }
  if (cl.kind != CommandLine::Kind::Bench || cl.bench.v_max_list.empty()) {
    throw Error("'" + file.string() + "' holds no bench sweep: " + shellJoin(words));
  }
  cl.bench.out_dir = bench_dir.string();
  return cl.bench;
}

std::string runCommandLine(const RunRequest& request) {
  std::vector<std::string> words{"real-explore"};
  const std::vector<std::string> args = canonicalRunArguments(request);
  words.insert(words.end(), args.begin(), args.end());
  return shellJoin(words);
}

bool jobDone(const BenchJob& job, const fs::path& bench_dir) {
  const fs::path run = bench_dir / job.run_dir;
  const auto command = readText(run / "command.txt");
  if (!command || command->substr(0, command->find('\n')) != runCommandLine(job.request)) return false;
  try {
    return readMetrics(run / "metrics.json").status != "interrupted";
  } catch (const Error&) {
    return false;
  }
}

int runBench(const BenchRequest& asked, const std::string& executable, std::ostream& out, std::ostream& err,
             bool out_is_terminal) {
  BenchRequest b = asked;
  std::vector<BenchJob> jobs;
  std::vector<std::string> args;
  try {
    if (const auto& from = asked.resume_dir ? asked.resume_dir : asked.collect_dir) {
      b = savedSweep(fs::absolute(*from).lexically_normal());
      b.jobs = asked.jobs;
      b.quiet = asked.quiet;
      b.list_jobs = asked.list_jobs;
      b.resume_dir = asked.resume_dir;
      b.collect_dir = asked.collect_dir;
    } else {
      b.v_max_list = benchSpeeds(b);
      b.out_dir = fs::absolute(b.out_dir).lexically_normal().string();
    }
    args = canonicalBenchArguments(b);
    jobs = benchJobs(b);
    if (b.collect_dir) return collect(b, jobs, out);
    if (!jobs.empty()) resolveScenario(jobs.front().request);  // a bad scenario fails once, not N times
    if (!b.resume_dir) checkBenchFolder(b, args, jobs);
  } catch (const Error& e) {
    err << "real-explore: " << e.what() << '\n';
    return kExitBadInput;
  }
  // From here on SIGINT and SIGTERM are taken between the children's events and while the files
  // are written (a listing is over at once: it keeps the default, immediate end).
  std::optional<HeldSignals> held;
  if (!b.list_jobs) held.emplace();
  const fs::path dir = b.out_dir;
  const bool created = !fs::exists(dir);
  std::vector<ChildSpec> specs;
  std::vector<std::size_t> spec_job;  // the job of each spec
  std::vector<std::optional<int>> status(jobs.size());
  try {
    fs::create_directories(dir);
    if (!b.resume_dir) writeSweepFile(dir, args);
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      if (b.resume_dir && jobDone(jobs[i], dir)) {
        status[i] = exitStatusOf(readMetrics(dir / jobs[i].run_dir / "metrics.json").status);
        continue;
      }
      if (b.list_jobs) {
        std::vector<std::string> words{executable};
        const auto run_args = jobArguments(jobs[i], b.resume_dir.has_value());
        words.insert(words.end(), run_args.begin(), run_args.end());
        out << shellJoin(words) << '\n';
        continue;
      }
      fs::create_directories(dir / jobs[i].run_dir);
      // The folder is the sweep's: each run may replace what an earlier attempt left there.
      specs.push_back(ChildSpec{jobArguments(jobs[i], true), dir / jobs[i].run_dir / "log.txt"});
      spec_job.push_back(i);
    }
  } catch (const std::exception& e) {
    err << "real-explore: --out '" << dir.string() << "': " << e.what() << '\n';
    return kExitBadInput;
  }
  if (b.list_jobs) return kExitComplete;

  std::size_t finished = 0, failed = 0;
  const bool live = out_is_terminal && !b.quiet;
  const auto on_done = [&](std::size_t, int s) {
    ++finished;
    if (s != kExitComplete) ++failed;
    if (live) out << "\rbench: " << finished << "/" << specs.size() << " runs done, " << failed << " failed\x1b[K" << std::flush;
  };
  const ChildrenResult result = runChildren(executable, specs, b.jobs, on_done);
  if (live) out << '\n';
  for (std::size_t k = 0; k < specs.size(); ++k) {
    if (result.status[k] != kNotStarted) status[spec_job[k]] = result.status[k];
  }

  std::vector<BenchRow> rows;
  for (std::size_t i = 0; i < jobs.size(); ++i) rows.push_back(benchRow(jobs[i], status[i], dir));
  const bool rejected = !specs.empty() && result.signal == 0 &&
                        std::all_of(result.status.begin(), result.status.end(), [](int s) { return s == kExitBadInput; });
  if (rejected) {
    err << "real-explore: every bench run rejected its input; the first said:\n"
        << readText(specs.front().log_file).value_or("(no log)\n");
    std::error_code ec;
    if (created) fs::remove_all(dir, ec);  // nothing of value: leave no folder behind
    return kExitBadInput;
  }
  try {
    writeSweepOutputs(rows, b);
  } catch (const Error& e) {
    err << "real-explore: " << e.what() << '\n';
    return kExitBadInput;
  }
  while (held->wait(0.0) != 0) {
  }  // one that came while the files were written counts too
  const int sig = result.signal != 0 ? result.signal : held->interrupted();
  if (!b.quiet || sig != 0) {
    (sig != 0 ? err : out) << "bench: " << tally(rows) << " -> " << (dir / "table.md").string() << '\n';
  }
  if (sig != 0) {
    err << "real-explore: bench interrupted by " << signalName(sig) << "; 'real-explore bench --resume " << dir.string()
        << "' finishes the sweep\n";
    return kExitInterrupted + sig;
  }
  return kExitComplete;
}

}  // namespace real::tool
