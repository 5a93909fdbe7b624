#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "real/sim/run_record.hpp"

namespace real::tool {

/// The compact byte encoding of replay.html's data (docs/usage.md, "The replay page"), which the
/// page's script decodes: unsigned LEB128 varints, signed values zigzag-mapped first, sorted
/// index sets as the gaps between successive members, points as deltas of coordinates rounded
/// to kReplayQuantum.
class ReplayBytes {
 public:
  void varint(std::uint64_t v);
  void signedVarint(std::int64_t v);
  /// count, then each member minus the previous (the first minus 0); `sorted` ascending.
  template <typename T>
  void sortedSet(const std::vector<T>& sorted) {
    varint(sorted.size());
    std::uint64_t prev = 0;
    for (const T& v : sorted) {
      varint(static_cast<std::uint64_t>(v) - prev);
      prev = static_cast<std::uint64_t>(v);
    }
  }
  /// count, then every point's rounded coordinates minus the previous point's (the first's minus 0).
  void points(const std::vector<Vec3>& points_W);
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// [m] the resolution of every position in replay.html.
constexpr double kReplayQuantum = 0.01;

/// Standard base64 (RFC 4648, with padding).
std::string base64(const std::vector<std::uint8_t>& bytes);

/// The data object replay.html's script reads: the run's title facts, V, the grid, the camera
/// corners, both paths, the coverage / pose-error timeline, the loop links and every frame
/// (record.replay must be set).
nlohmann::ordered_json replayData(const sim::RunRecord& record);

/// Where replay.html's three.js comes from: Debian's libjs-three (three.min.js and
/// OrbitControls.js), found when real-explore was configured; REAL_THREE_JS_DIR (a folder with
/// build/three.min.js and examples/js/controls/OrbitControls.js) overrides it.
std::filesystem::path threeJsDir();
/// Throws real::Error naming the file (and the package) when three.js cannot be read.
void checkReplayAssets();

/// The self-contained page: the template with three.js, its orbit controls and replayData()
/// inlined. Throws real::Error when three.js cannot be read.
std::string replayHtml(const sim::RunRecord& record);
/// Writes replayHtml() to `file`; throws real::Error naming the file on failure.
void writeReplay(const sim::RunRecord& record, const std::filesystem::path& file);

}  // namespace real::tool
