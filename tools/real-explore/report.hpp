#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "real/sim/run_record.hpp"

namespace real::tool {

/// Exit statuses of real-explore (docs/usage.md).
enum ExitStatus : int {
  kExitComplete = 0,        ///< run: exploration complete; bench: the sweep ran (see its table)
  kExitInternal = 1,        ///< an unexpected failure of the tool itself
  kExitBadInput = 2,        ///< bad arguments or files; the message names the problem
  kExitCollision = 3,       ///< run: the vehicle collided
  kExitStuckOrTimeout = 4,  ///< run: stuck (no progress) or out of simulated time
  /// run, bench: stopped by SIGINT or SIGTERM after writing what it had; the tool exits with
  /// 128 + the signal's number (130, 143), as a shell reports a process the signal ended.
  kExitInterrupted = 128,
};

/// The exit status of a run that ended with `outcome` (kExitInterrupted: add the signal).
int exitStatus(sim::RunRecord::Outcome outcome);
/// The exit status of a run whose metrics.json says `status` (exitStatus() of its outcome),
/// nullopt for a status no run ends with (an interruption's signal is not recorded).
std::optional<int> exitStatusOf(const std::string& status);

/// Percentile p in [0, 100] of `values` with linear interpolation between closest ranks:
/// with the values sorted x_0 <= ... <= x_{n-1} and h = (n - 1) p / 100, the result is
/// x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)) (Hyndman & Fan type 7, NumPy's
/// default). So p = 0 is the minimum, p = 100 the maximum, p = 50 the usual median.
/// Empty input gives nullopt, else real::sim::percentile (the same definition the simulator's
/// metrics use). Throws real::Error for p outside [0, 100] or a non-finite value.
std::optional<double> percentile(std::vector<double> values, double p);

/// Compute-time percentiles of the planning calls [ms]; null when there was no call.
struct PlanningPercentiles {
  std::optional<double> local_p50, local_p99, global_p50, global_p99;
};

/// Exactly the contents of metrics.json (docs/usage.md); nullopt is written as null: the run's
/// summary, its status and the planning-time percentiles.
struct RunMetrics : sim::RunSummary {
  /// "complete", "stuck", "collision", "timeout", "interrupted"; bench's results.csv adds
  /// "error" (a run that left no metrics.json) and "not run".
  std::string status;
  PlanningPercentiles planning_ms;
};

/// The keys of metrics.json in the order they are written.
const std::vector<std::string>& metricsKeys();

RunMetrics metricsOf(const sim::RunRecord& record);
/// metrics.json's object, keys in metricsKeys() order.
nlohmann::ordered_json toJson(const RunMetrics& metrics);
/// Throws real::Error naming the key when one is missing, extra, or of the wrong type.
RunMetrics metricsFromJson(const nlohmann::json& json);
/// Reads a metrics.json; throws real::Error naming the file when it cannot be read or parsed.
RunMetrics readMetrics(const std::filesystem::path& file);

/// TUM trajectory: one line `t x y z qx qy qz qw` per pose, the quaternion a rotation by yaw
/// about +z (qx = qy = 0, qz = sin(yaw/2), qw = cos(yaw/2)). evo_ape reads it.
void writeTum(const std::filesystem::path& file, const std::vector<sim::TimedPose>& poses);
/// Reads a TUM file (any unit quaternion; yaw is its heading). Lines starting with '#' skipped.
std::vector<sim::TimedPose> readTum(const std::filesystem::path& file);

/// events.csv: header `t,kind,detail,x,y,z`, one row per event; detail quoted when needed.
void writeEvents(const std::filesystem::path& file, const std::vector<sim::RunEvent>& events);
/// timeline.csv: header `t,coverage,ape_m,known`, the samples behind coverage.png and bench's ape.png.
void writeTimeline(const std::filesystem::path& file, const std::vector<sim::TimelineSample>& samples);
std::vector<sim::TimelineSample> readTimeline(const std::filesystem::path& file);

/// A CSV field, quoted (with "" for ") when it holds a comma, quote or line break.
std::string csvField(const std::string& text);
/// Splits one CSV line into fields, undoing csvField().
std::vector<std::string> splitCsvLine(const std::string& line);

/// Writes every output of a run into `dir` (created): command.txt (`command`: the run's
/// canonical command line, for telling a rerun of the same command), trajectory_gt.tum,
/// trajectory_est.tum, events.csv, timeline.csv, coverage.png, when record.map is set
/// topdown.png and map.bt, when record.replay is set replay.html, and metrics.json last. Each
/// file is renamed into place once complete, and an earlier metrics.json is removed first, so a
/// folder with a metrics.json holds one whole run. Throws real::Error naming the file that
/// could not be written.
void writeRunOutputs(const sim::RunRecord& record, const std::filesystem::path& dir, const std::string& command);

}  // namespace real::tool
