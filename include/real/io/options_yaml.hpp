#pragma once

#include <string>

#include "real/explorer/explorer_options.hpp"

namespace real {

/// Reading and writing ExplorerOptions as YAML (target real::yaml; the core target real::real
/// and its headers never see yaml-cpp).
///
/// The document mirrors the struct: top-level vehicle values (v_max, yaw_rate_max,
/// vehicle_radius, max_range, trajectory_length, resolution, loop_closing, ...), `bounds:
/// {min: [x, y, z], max: [x, y, z]}`, `camera: {width, height, h_fov_deg, v_fov_deg}` and one
/// section per module (`peacock`, `local`, `graph`, `global`, `loop`, `refinement`, `startup`,
/// `map`). Keys that are absent keep the value of `defaults`; an unknown key is an error that
/// names it (so a typo never silently leaves a default in place).

/// Parses YAML text. Throws real::Error naming the key and the problem; the result is validated.
ExplorerOptions parseExplorerOptions(const std::string& yaml, const ExplorerOptions& defaults = {});
/// Reads a YAML file. Throws real::Error naming the file when it cannot be read or parsed.
ExplorerOptions loadExplorerOptions(const std::string& path, const ExplorerOptions& defaults = {});
/// Writes every option (the complete document parseExplorerOptions reads back unchanged).
std::string dumpExplorerOptions(const ExplorerOptions& options);
/// Writes dumpExplorerOptions() to `path`. Throws real::Error naming the file on failure.
void saveExplorerOptions(const ExplorerOptions& options, const std::string& path);

}  // namespace real
