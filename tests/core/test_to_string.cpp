// One convention for every public status and mode enum: toString gives each value its own
// lowercase, hyphenated name (what logs, events.csv and the README's tables use).
#include <catch2/catch.hpp>

#include <cctype>
#include <set>
#include <string>
#include <vector>

#include <real/baselines/baseline_vehicle.hpp>
#include <real/baselines/nbvp.hpp>
#include <real/baselines/nearest_frontier.hpp>
#include <real/real.hpp>

namespace {

template <typename E>
void requireNames(std::initializer_list<E> values, const std::string& enum_name, bool has_unknown_value = false) {
  std::set<std::string> seen;
  for (E v : values) {
    const std::string name = real::toString(v);
    INFO(enum_name << " value " << static_cast<int>(v) << " -> '" << name << "'");
    if (!has_unknown_value) CHECK(name != "unknown");  // the fallback of an unlisted value
    CHECK(!name.empty());
    for (char c : name) CHECK((std::islower(static_cast<unsigned char>(c)) || c == '-' || std::isdigit(static_cast<unsigned char>(c))));
    CHECK(seen.insert(name).second);  // distinct
  }
}

}  // namespace

TEST_CASE("Every public status enum has one name per value through toString", "[core][to_string]") {
  using namespace real;
  requireNames({ExplorerMode::Startup, ExplorerMode::Local, ExplorerMode::Global, ExplorerMode::LoopClosing,
                ExplorerMode::ReturnHome, ExplorerMode::Finished}, "ExplorerMode");
  requireNames({PlanStatus::NewTrajectory, PlanStatus::Unchanged, PlanStatus::Finished}, "PlanStatus");
  requireNames({Trigger::None, Trigger::DeadEnd, Trigger::CollisionAhead, Trigger::Blocked, Trigger::NewFrontier,
                Trigger::PathBlocked, Trigger::LoopCandidate, Trigger::GoalReached, Trigger::NoReachableFrontier,
                Trigger::Discontinuity}, "Trigger");
  requireNames({LocalPlanStatus::Found, LocalPlanStatus::CollisionAhead, LocalPlanStatus::DeadEnd,
                LocalPlanStatus::Blocked}, "LocalPlanStatus");
  requireNames({EntryState::YawRateExceeded, EntryState::FirstStepBlocked, EntryState::NoClearSecondStep,
                EntryState::Clear}, "EntryState");
  requireNames({GlobalPlanStatus::Found, GlobalPlanStatus::NoReachableCluster, GlobalPlanStatus::StartNotConnected},
               "GlobalPlanStatus");
  requireNames({CandidateStatus::Reachable, CandidateStatus::NoNodeInSight, CandidateStatus::Unreachable},
               "CandidateStatus");
  requireNames({GlobalSearch::SingleDijkstra, GlobalSearch::AStarPerCluster}, "GlobalSearch");
  requireNames({LoopClosingStatus::Found, LoopClosingStatus::Disabled, LoopClosingStatus::Refractory,
                LoopClosingStatus::NoCandidate, LoopClosingStatus::Unreachable}, "LoopClosingStatus");
  requireNames({LoopCandidateVerdict::Accepted, LoopCandidateVerdict::GeodesicallyNear,
                LoopCandidateVerdict::BelowThreshold, LoopCandidateVerdict::AlreadyClosed}, "LoopCandidateVerdict");
  requireNames({GraphFlightStatus::Found, GraphFlightStatus::NoClearTrajectory}, "GraphFlightStatus");
  requireNames({GraphFlightMethod::Refined, GraphFlightMethod::SlowedThenRefined, GraphFlightMethod::BrakedThenRefined,
                GraphFlightMethod::StopAndGo},
               "GraphFlightMethod");
  requireNames({PathStatus::Found, PathStatus::Unreachable}, "PathStatus");
  requireNames({EscapeStatus::NotNeeded, EscapeStatus::Found, EscapeStatus::NoEscape}, "EscapeStatus");
  requireNames({RefinementStatus::Found, RefinementStatus::AlreadyThere, RefinementStatus::PathBlocked,
                RefinementStatus::RepairFailed}, "RefinementStatus");
  requireNames({BrakingStatus::Found, BrakingStatus::TooFast}, "BrakingStatus");
  requireNames({YawMode::FollowVelocity, YawMode::Profile}, "YawMode");
  requireNames({Occupancy::Unknown, Occupancy::Free, Occupancy::Occupied}, "Occupancy", true);
  CHECK(std::string(toString(Occupancy::Free)) == "free");
  requireNames({InsertionMode::Downsampled, InsertionMode::Exact}, "InsertionMode");
  requireNames({FrontierSearchStatus::Found, FrontierSearchStatus::NoTarget, FrontierSearchStatus::StartBlocked,
                FrontierSearchStatus::Unreachable}, "FrontierSearchStatus");
  requireNames({SmoothFlightStatus::Found, SmoothFlightStatus::PathBlocked, SmoothFlightStatus::RepairFailed,
                SmoothFlightStatus::NotClear, SmoothFlightStatus::AlreadyThere}, "SmoothFlightStatus");
  requireNames({NbvStatus::Found, NbvStatus::NoGain, NbvStatus::Stuck}, "NbvStatus");
  CHECK(std::string(toString(GlobalPlanStatus::NoReachableCluster)) == "no-reachable-cluster");
  CHECK(std::string(toString(LocalPlanStatus::Blocked)) == "blocked");
}
