#pragma once

#include <chrono>
#include <functional>
#include <ostream>
#include <string>

#include "real/sim/run_record.hpp"

namespace real::tool {

/// What the simulation loop reports while it runs.
struct Progress {
  double sim_time_s = 0.0;  ///< [s]
  double coverage = 0.0;    ///< [0, 1]
  std::string mode;         ///< the Explorer's mode, e.g. "local", "global", "loop-closing"
  double speed_mps = 0.0;   ///< [m/s] current true speed
};
/// Called by the loop as often as it likes; the printer throttles.
using ProgressCallback = std::function<void(const Progress&)>;

/// Prints progress and the final summary. Live: one line rewritten in place (for a terminal),
/// at most 10 times per wall-clock second. Summary: only the final summary. Quiet: nothing.
class ProgressPrinter {
 public:
  enum class Mode { Live, Summary, Quiet };
  ProgressPrinter(std::ostream& out, Mode mode) : out_(out), mode_(mode) {}

  void update(const Progress& p);
  /// Ends the live line and prints the summary of `record` with its output folder.
  void finish(const sim::RunRecord& record, const std::string& out_dir);

  /// The live line's text (no carriage return), for tests and the printer.
  static std::string progressLine(const Progress& p);
  static std::string summary(const sim::RunRecord& record, const std::string& out_dir);

 private:
  std::ostream& out_;
  Mode mode_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace real::tool
