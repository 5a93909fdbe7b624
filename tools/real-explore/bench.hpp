#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "real-explore/canvas.hpp"
#include "real-explore/cli.hpp"
#include "real-explore/report.hpp"

namespace real::tool {

/// One run of a sweep: what to run and where its outputs go (relative to the bench folder).
struct BenchJob {
  RunRequest request;
  std::string run_dir;  ///< "runs/<planner>-v<vmax>-s<seed>"
};
/// Every (planner, v_max, seed 1..runs) of `bench`, planners outermost, seeds innermost.
std::vector<BenchJob> benchJobs(const BenchRequest& bench);

/// One row of results.csv: the run's metrics.json, or only what was asked when the run left
/// no metrics.json: status "error" (it crashed or rejected its input; see its log.txt),
/// "interrupted" (a signal ended it before it could write) or "not run".
struct BenchRow {
  RunMetrics metrics;
  bool has_metrics = false;
  std::optional<int> exit_status;  ///< none: not run, or not known (a collected interruption)
  std::string run_dir;
  bool has_replay = false;  ///< the run wrote run_dir/replay.html (linked from table.md)

  /// Complete, with an exploration time: the only runs whose T_exp enters the mean.
  bool succeeded() const;
  /// Interrupted or not run: no result yet, rather than a failure (`bench --resume` runs it).
  bool missing() const;
};
/// The row for `job` after its process ended with `exit_status` (none: not started), reading
/// its metrics.json. Without one: "not run" when it was not started, "interrupted" when SIGINT
/// or SIGTERM ended it (status 130 or 143), else "error".
BenchRow benchRow(const BenchJob& job, std::optional<int> exit_status, const std::filesystem::path& bench_dir);

/// results.csv's header: metrics.json's keys with planning_ms flattened
/// (planning_ms_local_p50, ...), then exit_status and run_dir.
const std::vector<std::string>& resultsColumns();
void writeResultsCsv(const std::filesystem::path& file, const std::vector<BenchRow>& rows);

/// Sample mean and standard deviation (n - 1 in the denominator; 0 for one value).
struct MeanStd {
  double mean = 0.0, std = 0.0;
  std::size_t n = 0;
};
MeanStd meanStd(const std::vector<double>& values);

/// table.md: the paper's Table II form (docs/usage.md says how failures are shown), a second
/// table over completed runs only, and links to every run's replay.html. Missing runs
/// (BenchRow::missing) are not failures: a note above the tables counts them, and a cell whose
/// runs are partly missing says how many of its runs it averages.
std::string tableMarkdown(const std::vector<BenchRow>& rows, const std::vector<std::string>& planners,
                          const std::vector<double>& v_max_list, int runs);

/// The median run of each planner at `v_max` by exploration time (failed runs count as
/// infinitely long, ties broken by seed, missing runs left out): index (n - 1) / 2 of the
/// sorted runs.
std::optional<BenchRow> medianRun(const std::vector<BenchRow>& rows, const std::string& planner, double v_max);

/// ape.png: one panel per v_max, the median run of each planner (timeline.csv of its folder).
Canvas drawBenchApe(const std::vector<BenchRow>& rows, const std::vector<std::string>& planners,
                    const std::vector<double>& v_max_list, const std::filesystem::path& bench_dir);

}  // namespace real::tool
