#include "real-explore/bench.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "real-explore/pictures.hpp"
#include "real/core/error.hpp"

namespace real::tool {
namespace {

namespace fs = std::filesystem;

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

/// A number exact enough to recompute the table's means from results.csv.
std::string exactCell(double v) { return fmt("%.9g", v); }
std::string cell(const std::optional<double>& v) { return v ? exactCell(*v) : std::string(); }

std::string meanStdCell(const std::vector<double>& values, const char* format) {
  const MeanStd m = meanStd(values);
  return fmt(format, m.mean) + " ± " + fmt(format, m.std);
}

bool sameSpeed(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); }

std::vector<const BenchRow*> select(const std::vector<BenchRow>& rows, const std::string& planner, double v) {
  std::vector<const BenchRow*> out;
  for (const BenchRow& r : rows) {
    if (r.metrics.planner == planner && sameSpeed(r.metrics.v_max, v)) out.push_back(&r);
  }
  return out;
}

}  // namespace

std::vector<BenchJob> benchJobs(const BenchRequest& b) {
  std::vector<BenchJob> jobs;
  for (const std::string& planner : b.planners) {
    for (double v : b.v_max_list) {
      for (int seed = 1; seed <= b.runs; ++seed) {
        BenchJob job;
        job.request = b.base;
        job.request.planner = planner;
        job.request.v_max = v;
        job.request.seed = static_cast<std::uint64_t>(seed);
        job.request.quiet = true;
        job.run_dir = "runs/" + planner + "-v" + formatNumber(v) + "-s" + std::to_string(seed);
        job.request.out_dir = (fs::path(b.out_dir) / job.run_dir).string();
        jobs.push_back(job);
      }
    }
  }
  return jobs;
}

bool BenchRow::succeeded() const {
  return has_metrics && metrics.status == "complete" && metrics.exploration_time_s.has_value();
}

bool BenchRow::missing() const { return metrics.status == "interrupted" || metrics.status == "not run"; }

BenchRow benchRow(const BenchJob& job, std::optional<int> exit_status, const fs::path& bench_dir) {
  BenchRow row;
  row.exit_status = exit_status;
  row.run_dir = job.run_dir;
  row.has_replay = fs::is_regular_file(bench_dir / job.run_dir / "replay.html");
  const fs::path file = bench_dir / job.run_dir / "metrics.json";
  if (fs::is_regular_file(file)) {
    try {
      row.metrics = readMetrics(file);
      row.has_metrics = true;
    } catch (const Error&) {
      row.has_metrics = false;  // a truncated file from a crashed run: reported as "error"
    }
  }
  if (!row.has_metrics) {
    row.metrics = RunMetrics{};
    const bool signalled = exit_status && (*exit_status == kExitInterrupted + SIGINT || *exit_status == kExitInterrupted + SIGTERM);
    row.metrics.status = !exit_status ? "not run" : signalled ? "interrupted" : "error";
    row.metrics.planner = job.request.planner;
    row.metrics.world = worldName(job.request);
    row.metrics.seed = job.request.seed;
    row.metrics.v_max = job.request.v_max.value_or(0.0);  // benchJobs() sets it
  }
  return row;
}

const std::vector<std::string>& resultsColumns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c;
    for (const std::string& k : metricsKeys()) {
      if (k == "planning_ms") {
        for (const char* p : {"local_p50", "local_p99", "global_p50", "global_p99"}) c.push_back("planning_ms_" + std::string(p));
      } else {
        c.push_back(k);
      }
    }
    c.push_back("exit_status");
    c.push_back("run_dir");
    return c;
  }();
  return columns;
}

void writeResultsCsv(const fs::path& file, const std::vector<BenchRow>& rows) {
  std::ofstream out(file);
  if (!out) throw Error("cannot write '" + file.string() + "'");
  const auto& cols = resultsColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << '\n';
  for (const BenchRow& r : rows) {
    const RunMetrics& m = r.metrics;
    std::vector<std::string> f{csvField(m.status), csvField(m.planner), csvField(m.world),
                               std::to_string(m.seed), exactCell(m.v_max)};
    if (r.has_metrics) {
      for (const auto& v : {m.exploration_time_s, m.t90_s, m.t95_s, m.t99_s}) f.push_back(cell(v));
      for (double v : {m.coverage, m.known_fraction, m.free_as_occupied, m.occupied_as_free, m.explorable_volume_m3, m.explored_volume_m3, m.path_length_m, m.mean_speed_mps}) {
        f.push_back(exactCell(v));
      }
      f.push_back(std::to_string(m.collisions));
      f.push_back(cell(m.pose_rmse_m));
      for (int n : {m.loop_closures, m.loop_closures_active, m.loop_closures_passive}) f.push_back(std::to_string(n));
      const PlanningPercentiles& p = m.planning_ms;
      for (const auto& v : {p.local_p50, p.local_p99, p.global_p50, p.global_p99}) f.push_back(cell(v));
      f.push_back(exactCell(m.sim_time_s));
      f.push_back(exactCell(m.wall_time_s));
    } else {
      f.resize(cols.size() - 2);  // nothing measured
    }
    f.push_back(r.exit_status ? std::to_string(*r.exit_status) : std::string());
    f.push_back(csvField(r.run_dir));
    for (std::size_t i = 0; i < f.size(); ++i) out << (i ? "," : "") << f[i];
    out << '\n';
  }
  out.flush();
  if (!out) throw Error("writing '" + file.string() + "' failed");
}

MeanStd meanStd(const std::vector<double>& values) {
  MeanStd m;
  m.n = values.size();
  if (values.empty()) return m;
  for (double v : values) m.mean += v;
  m.mean /= static_cast<double>(m.n);
  if (m.n > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - m.mean) * (v - m.mean);
    m.std = std::sqrt(ss / static_cast<double>(m.n - 1));
  }
  return m;
}

std::string tableMarkdown(const std::vector<BenchRow>& rows, const std::vector<std::string>& planners,
                          const std::vector<double>& v_max_list, int runs) {
  const std::string world = rows.empty() ? std::string("?") : rows.front().metrics.world;
  std::ostringstream md;
  md << "# real-explore bench: " << world << "\n\n"
     << runs << " runs (seeds 1.." << runs << ") per planner and speed. T_exp: exploration time [s], "
     << "δ_pose: pose RMSE [m]; mean ± sample standard deviation over runs.\n"
     << "As in the paper's Table II, `∞ (n)` means n runs failed (stuck, collision, timeout, or error) "
     << "and then δ_pose is `×`; `n/a`: no run reported a pose RMSE. Completed runs alone are in the "
     << "second table.\n\n";
  const auto n_status = [&rows](const char* status) {
    return std::count_if(rows.begin(), rows.end(), [status](const BenchRow& r) { return r.metrics.status == status; });
  };
  const auto n_missing = std::count_if(rows.begin(), rows.end(), [](const BenchRow& r) { return r.missing(); });
  if (n_missing > 0) {
    md << "**Incomplete sweep**: " << static_cast<long>(rows.size()) - n_missing << " of " << rows.size()
       << " runs have results; " << n_status("interrupted") << " interrupted, " << n_status("not run")
       << " not run. `real-explore bench --resume` on this folder runs them; a cell over fewer runs "
       << "than the sweep says `(k of n)`.\n\n";
  }

  md << "| map | v_max |";
  for (const auto& p : planners) md << ' ' << p << " T_exp [s] | " << p << " δ_pose [m] |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < planners.size(); ++i) md << "---|---|";
  md << '\n';
  for (double v : v_max_list) {
    md << "| " << world << " | " << formatNumber(v) << " m/s |";
    for (const auto& p : planners) {
      const auto sel = select(rows, p, v);
      std::vector<double> t, rmse;
      std::size_t failed = 0, missing = 0;
      for (const BenchRow* r : sel) {
        if (r->missing()) {
          ++missing;
          continue;
        }
        if (!r->succeeded()) {
          ++failed;
          continue;
        }
        t.push_back(*r->metrics.exploration_time_s);
        if (r->metrics.pose_rmse_m) rmse.push_back(*r->metrics.pose_rmse_m);
      }
      if (sel.empty() || missing == sel.size()) {
        md << " – | – |";
      } else if (failed > 0) {
        md << " ∞ (" << failed << ") | × |";
      } else {
        md << ' ' << meanStdCell(t, "%.1f");
        if (missing > 0) md << " (" << t.size() << " of " << sel.size() << ")";
        md << " | " << (rmse.empty() ? std::string("n/a") : meanStdCell(rmse, "%.2f"));
        if (!rmse.empty() && rmse.size() < t.size()) md << " (" << rmse.size() << " of " << t.size() << ")";
        md << " |";
      }
    }
    md << '\n';
  }

  md << "\n## Completed runs only\n\n"
     << "| map | v_max | planner | completed | T_exp [s] | δ_pose [m] | coverage [%] | known [%] | mean speed [m/s] | "
        "failures |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (double v : v_max_list) {
    for (const auto& p : planners) {
      const auto sel = select(rows, p, v);
      std::vector<double> t, rmse, cov, known, speed;
      std::map<std::string, int> failures;
      for (const BenchRow* r : sel) {
        if (!r->succeeded()) {
          ++failures[r->metrics.status];
          continue;
        }
        t.push_back(*r->metrics.exploration_time_s);
        if (r->metrics.pose_rmse_m) rmse.push_back(*r->metrics.pose_rmse_m);
        cov.push_back(100.0 * r->metrics.coverage);
        known.push_back(100.0 * r->metrics.known_fraction);
        speed.push_back(r->metrics.mean_speed_mps);
      }
      std::string why;
      for (const auto& [status, n] : failures) why += (why.empty() ? "" : ", ") + std::to_string(n) + " " + status;
      md << "| " << world << " | " << formatNumber(v) << " m/s | " << p << " | " << t.size() << "/" << sel.size()
         << " | " << (t.empty() ? "–" : meanStdCell(t, "%.1f")) << " | "
         << (rmse.empty() ? "–" : meanStdCell(rmse, "%.2f")) << " | " << (cov.empty() ? "–" : meanStdCell(cov, "%.1f"))
         << " | " << (known.empty() ? "–" : meanStdCell(known, "%.1f")) << " | " << (speed.empty() ? "–" : meanStdCell(speed, "%.2f")) << " | " << (why.empty() ? "none" : why)
         << " |\n";
    }
  }

  // Each run's replay.html, by planner and speed, for watching any run in 3-D.
  bool any_replay = false;
  for (const BenchRow& r : rows) any_replay = any_replay || r.has_replay;
  if (any_replay) {
    md << "\n## Replays\n\nEach run's `replay.html` (opens offline in a browser), by seed; the status of a "
          "run that did not complete follows its seed.\n\n";
    for (double v : v_max_list) {
      for (const auto& p : planners) {
        std::string links;
        for (const BenchRow* r : select(rows, p, v)) {
          if (!r->has_replay) continue;
          links += (links.empty() ? "" : " · ") + std::string("[s") + std::to_string(r->metrics.seed) +
                   (r->succeeded() ? "" : " " + r->metrics.status) + "](" + r->run_dir + "/replay.html)";
        }
        if (!links.empty()) md << "- " << p << ", " << formatNumber(v) << " m/s: " << links << '\n';
      }
    }
  }
  return md.str();
}

std::optional<BenchRow> medianRun(const std::vector<BenchRow>& rows, const std::string& planner, double v) {
  auto sel = select(rows, planner, v);
  sel.erase(std::remove_if(sel.begin(), sel.end(), [](const BenchRow* r) { return r->missing(); }), sel.end());
  if (sel.empty()) return std::nullopt;
  const auto key = [](const BenchRow* r) {
    return std::make_pair(r->succeeded() ? *r->metrics.exploration_time_s : std::numeric_limits<double>::infinity(),
                          r->metrics.seed);
  };
  std::sort(sel.begin(), sel.end(), [&](const BenchRow* a, const BenchRow* b) { return key(a) < key(b); });
  return *sel[(sel.size() - 1) / 2];
}

Canvas drawBenchApe(const std::vector<BenchRow>& rows, const std::vector<std::string>& planners,
                    const std::vector<double>& v_max_list, const fs::path& bench_dir) {
  std::vector<ApePanel> panels;
  for (double v : v_max_list) {
    ApePanel panel;
    panel.title = "v_max = " + formatNumber(v) + " m/s";
    for (std::size_t k = 0; k < planners.size(); ++k) {
      const auto median = medianRun(rows, planners[k], v);
      if (!median) continue;
      ApeSeries s;
      s.colour = k;
      const RunMetrics& m = median->metrics;
      s.label = planners[k] + " (seed " + std::to_string(m.seed) + ", " +
                (median->succeeded() ? fmt("%.0f s", *m.exploration_time_s) : m.status) + ")";
      const fs::path timeline = bench_dir / median->run_dir / "timeline.csv";
      if (fs::is_regular_file(timeline)) {
        s.samples = readTimeline(timeline);
      } else {
        s.label += " no timeline";
      }
      panel.series.push_back(s);
    }
    panels.push_back(panel);
  }
  return drawApe(panels);
}

}  // namespace real::tool
