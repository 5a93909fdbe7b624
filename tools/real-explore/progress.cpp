#include "real-explore/progress.hpp"

#include <cstdio>

namespace real::tool {

std::string ProgressPrinter::progressLine(const Progress& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "t %7.1f s | coverage %5.1f %% | mode %-12s | speed %4.2f m/s",
                p.sim_time_s, 100.0 * p.coverage, p.mode.c_str(), p.speed_mps);
  return buf;
}

std::string ProgressPrinter::summary(const sim::RunRecord& r, const std::string& out_dir) {
  char buf[512];
  const double t = r.exploration_time_s ? *r.exploration_time_s : r.sim_time_s;
  char rmse[32] = "n/a";
  if (r.pose_rmse_m) std::snprintf(rmse, sizeof rmse, "%.2f m", *r.pose_rmse_m);
  std::snprintf(buf, sizeof buf,
                "%s: %s after %.1f s simulated (%.1f s wall) | coverage %.1f %% | path %.1f m | "
                "mean speed %.2f m/s | pose RMSE %s | %d loop closures | %d collisions -> %s",
                r.planner.c_str(), sim::toString(r.outcome), t, r.wall_time_s, 100.0 * r.coverage,
                r.path_length_m, r.mean_speed_mps, rmse, r.loop_closures, r.collisions, out_dir.c_str());
  return buf;
}

void ProgressPrinter::update(const Progress& p) {
  if (mode_ != Mode::Live) return;
  const auto now = std::chrono::steady_clock::now();
  if (printed_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  printed_ = true;
  out_ << '\r' << progressLine(p) << "\x1b[K" << std::flush;  // erase the rest of the old line
}

void ProgressPrinter::finish(const sim::RunRecord& record, const std::string& out_dir) {
  if (mode_ == Mode::Quiet) return;
  if (printed_) out_ << '\r' << "\x1b[K";
  out_ << summary(record, out_dir) << '\n' << std::flush;
}

}  // namespace real::tool
