// libFuzzer target: the scenario loader (scenario.yaml, yaml-cpp). The input is written as
// scenario.yaml into a fresh folder that also holds a one-box world w.world and a models/
// folder (so world and model_path keys can resolve), followed by the files it marks
// (fuzz_files.hpp). Properties: only real::Error escapes; an accepted scenario passes
// Scenario::validate(), its paths exist, and its world loads or is refused with real::Error.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_common.hpp"
#include "fuzz_files.hpp"
#include "real/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16384) return -1;
  using real::fuzz::check;
  const auto files = real::fuzz::splitFiles(std::string(reinterpret_cast<const char*>(data), size), "scenario.yaml");
  const std::filesystem::path dir = real::fuzz::freshFolder("scenario");
  std::filesystem::create_directories(dir / "models");
  std::ofstream(dir / "w.world") << "<sdf version='1.6'><world name='w'><model name='m'><static>true</static>"
                                    "<link name='l'><collision name='c'><geometry><box><size>1 1 1</size></box>"
                                    "</geometry></collision></link></model></world></sdf>";
  real::fuzz::writeFiles(dir, files);
  try {
    const real::sim::Scenario s = real::sim::loadScenario((dir / "scenario.yaml").string());
    try {
      s.validate();
    } catch (const real::Error& e) {
      real::fuzz::fail(std::string("an accepted scenario fails validate(): ") + e.what());
    }
    for (const std::string& m : s.model_paths) check(std::filesystem::is_directory(m), "a model path is no folder");
    if (s.world.rfind("builtin:", 0) != 0) check(std::filesystem::is_regular_file(s.world), "the world file does not exist");
    // Built-in worlds are generated from the seed (cheap); files go through the SDF loader.
    (void)real::sim::loadScenarioWorld(s);
  } catch (const real::Error&) {
  }
  return 0;
}
