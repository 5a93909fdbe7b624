#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "real/baselines/baseline_vehicle.hpp"
#include "real/baselines/nbvp.hpp"
#include "real/baselines/nearest_frontier.hpp"
#include "real/sim/agent.hpp"

namespace real {
struct ExplorerOptions;
}

namespace real::sim {

/// The nearest-frontier baseline (Yamauchi 1997) as an agent named "nearest-frontier".
/// Throws real::Error (NearestFrontierOptions::validate) on invalid options.
std::unique_ptr<Agent> makeNearestFrontierAgent(const NearestFrontierOptions& options);

/// The receding-horizon next-best-view baseline (Bircher et al. 2016) as an agent named "nbvp".
/// Throws real::Error (NbvpOptions::validate) on invalid options.
std::unique_ptr<Agent> makeNbvpAgent(const NbvpOptions& options);

/// The vehicle, sensor and map of `options` (resolved), for a baseline that is to fly exactly
/// what REAL flies.
BaselineVehicle baselineVehicleFrom(const ExplorerOptions& options);

/// The options makeAgent() gives a baseline: the defaults (docs/baselines.md) with the vehicle
/// of `options` and, for nbvp, the sampler's `seed`.
NbvpOptions nbvpOptionsFrom(const ExplorerOptions& options, std::uint64_t seed);
NearestFrontierOptions nearestFrontierOptionsFrom(const ExplorerOptions& options);

/// The baselines' own options for makeAgent(); unset = nbvpOptionsFrom() /
/// nearestFrontierOptionsFrom() (a set one is used as it is, vehicle and seed included).
struct BaselineOptions {
  std::optional<NbvpOptions> nbvp;
  std::optional<NearestFrontierOptions> nearest_frontier;
};

/// Every planner makeAgent() knows: "real", "real-nolc", "nearest-frontier", "nbvp".
const std::vector<std::string>& agentNames();

/// The planner `name` with the vehicle, sensor and map of `options`; `seed` seeds a sampling
/// planner (nbvp). "real-nolc" is REAL with options.loop_closing off. Throws real::Error naming
/// the unknown name and listing agentNames().
std::unique_ptr<Agent> makeAgent(const std::string& name, const ExplorerOptions& options, std::uint64_t seed,
                                 const BaselineOptions& baselines = {});

}  // namespace real::sim
