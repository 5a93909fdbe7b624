// libFuzzer target: the planner options file of `real-explore --config` (real::yaml and
// real::baselines): the Explorer's keys, the `nbvp:` and `nearest_frontier:` sections, and the
// baseline vehicle document. Properties: only real::Error escapes, and whatever is accepted dumps to a document
// that reads back to the same dump (nothing lost or changed on the way).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "real/baselines/options_yaml.hpp"
#include "real/io/options_yaml.hpp"

namespace {

using real::fuzz::check;

real::Aabb volume() { return real::Aabb{real::Vec3(0, 0, 0), real::Vec3(24, 28, 3)}; }

template <typename T, typename Parse, typename Dump>
void roundTrip(const T& accepted, Parse&& parse, Dump&& dump, const char* what) {
  const std::string text = dump(accepted);
  std::string again;
  try {
    again = dump(parse(text));
  } catch (const real::Error& e) {
    real::fuzz::fail(std::string(what) + ": the dump of accepted options is rejected: " + e.what() + "\n" + text);
  }
  check(again == text, std::string(what) + ": dump -> parse -> dump changed the document:\n" + text + "---\n" + again);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16384) return -1;  // an options file is a few kB; longer inputs only slow the search
  const std::string text(reinterpret_cast<const char*>(data), size);
  real::ExplorerOptions defaults;
  defaults.bounds = volume();
  try {
    const real::PlannerOptionsFile file = real::parsePlannerOptionsFile(text, defaults);
    roundTrip(
        file.explorer, [&](const std::string& t) { return real::parseExplorerOptions(t, defaults); },
        [](const real::ExplorerOptions& o) { return real::dumpExplorerOptions(o); }, "ExplorerOptions");
    real::NbvpOptions nbvp;
    nbvp.vehicle.bounds = volume();
    if (!file.nbvp.empty()) {
      try {
        roundTrip(
            real::parseNbvpOptions(file.nbvp, nbvp), [&](const std::string& t) { return real::parseNbvpOptions(t, nbvp); },
            [](const real::NbvpOptions& o) { return real::dumpNbvpOptions(o); }, "NbvpOptions");
      } catch (const real::Error&) {
      }
    }
    real::NearestFrontierOptions nf;
    nf.vehicle.bounds = volume();
    if (!file.nearest_frontier.empty()) {
      try {
        roundTrip(
            real::parseNearestFrontierOptions(file.nearest_frontier, nf),
            [&](const std::string& t) { return real::parseNearestFrontierOptions(t, nf); },
            [](const real::NearestFrontierOptions& o) { return real::dumpNearestFrontierOptions(o); },
            "NearestFrontierOptions");
      } catch (const real::Error&) {
      }
    }
  } catch (const real::Error&) {
  }
  real::BaselineVehicle vehicle;
  vehicle.bounds = volume();
  try {
    roundTrip(
        real::parseBaselineVehicle(text, vehicle), [&](const std::string& t) { return real::parseBaselineVehicle(t, vehicle); },
        [](const real::BaselineVehicle& v) { return real::dumpBaselineVehicle(v); }, "BaselineVehicle");
  } catch (const real::Error&) {
  }
  return 0;
}
