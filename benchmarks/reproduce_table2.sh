#!/usr/bin/env bash
# Reproduces the paper's Table II setting with real-explore bench (issue 10; docs/RESULTS.md):
#   small_maze at v_max 0.75, 1.5, 2.5 m/s and pittsburgh_mine at 2.5, 3.5 m/s,
#   planners real, real-nolc, nearest-frontier, nbvp, 10 seeds each, Table I settings from the
#   scenario files. Not part of CI: on 2 cores it takes many hours.
#
# Run again after an interruption (Ctrl-C, a reboot), it resumes: each sweep folder that holds
# a bench.json is finished with `bench --resume`, skipping the runs already done.
#
# Usage: benchmarks/reproduce_table2.sh [OUT_DIR] [JOBS]
#   OUT_DIR  default: table2 (relative paths are taken from the repository root)
#   JOBS     parallel runs, default: the number of cores
# Environment: REAL_EXPLORE (the executable, default build/release/tools/real-explore),
#              REAL_SHARED_DIR (default ../shared from the repository root), RUNS (default 10).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-table2}"
jobs="${2:-$(nproc 2>/dev/null || echo 2)}"
runs="${RUNS:-10}"
exe="${REAL_EXPLORE:-build/release/tools/real-explore}"
shared="${REAL_SHARED_DIR:-../shared}"
planners="real,real-nolc,nearest-frontier,nbvp"

if [[ ! -x "$exe" ]]; then
  echo "reproduce_table2.sh: real-explore not found at '$exe' (build with: cmake --preset release && cmake --build --preset release, or set REAL_EXPLORE)" >&2
  exit 2
fi
for world in small_maze pittsburgh_mine; do
  if [[ ! -f "$shared/worlds/$world/scenario.yaml" ]]; then
    echo "reproduce_table2.sh: the shared worlds are missing: '$shared/worlds/$world/scenario.yaml' does not exist" >&2
    echo "  (they live in ../shared/worlds next to the repository; set REAL_SHARED_DIR to their parent folder)" >&2
    exit 2
  fi
done

mkdir -p "$out"
echo "real-explore: $exe; shared worlds: $shared; $runs seeds; $jobs jobs; out: $out"
echo "commit: $(git -C "$root" rev-parse HEAD 2>/dev/null || echo unknown)" | tee "$out/commit.txt"

# sweep DIR ARGS...: bench ARGS into DIR, or finish the sweep DIR already holds.
sweep() {
  local dir="$1"
  shift
  if [[ -f "$dir/bench.json" ]]; then
    "$exe" bench --resume "$dir" --jobs "$jobs"
  else
    "$exe" bench "$@" --jobs "$jobs" --out "$dir"
  fi
}

# Simulated-time limits well above what the planners need, so that a run ends complete, stuck
# (no progress for 300 s, the paper's rule) or in a collision rather than at the limit: at
# 0.75 m/s REAL needs 1,100-1,300 s in small_maze (the bench's default 1200 s cut 2 of 3 runs
# on 2026-12-19), and in the mine it had explored about a fifth in 900 s.
sweep "$out/small_maze" --scenario "$shared/worlds/small_maze/scenario.yaml" --vmax 0.75,1.5,2.5 \
  --planners "$planners" --runs "$runs" --max-time 2400
sweep "$out/pittsburgh_mine" --scenario "$shared/worlds/pittsburgh_mine/scenario.yaml" --vmax 2.5,3.5 \
  --planners "$planners" --runs "$runs" --max-time 3600

# Loop closures per run, active (recognised during a loop-closing flight or on its arrival)
# and passive (every other), by planner and speed: the mean of each from results.csv.
closures() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    $col["status"] != "error" {
      k = $col["planner"] " v" $col["v_max"]
      if (!(k in n)) order[++m] = k
      n[k]++; a[k] += $col["loop_closures_active"]; p[k] += $col["loop_closures_passive"]
    }
    END { for (j = 1; j <= m; j++) { k = order[j]
      printf "  %-28s %6.1f active, %6.1f passive loop closures per run (%d runs)\n", k, a[k] / n[k], p[k] / n[k], n[k] } }' "$1"
}
for world in small_maze pittsburgh_mine; do
  echo "$world:"
  closures "$out/$world/results.csv"
done | tee "$out/closures.txt"

echo "tables: $out/small_maze/table.md and $out/pittsburgh_mine/table.md; loop closures: $out/closures.txt"
