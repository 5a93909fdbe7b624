#pragma once

#include <filesystem>

#include "real/map/map_view.hpp"

namespace real::tool {

/// Writes the known voxels of `map` (inside V) as an OctoMap binary file (`.bt`, opens in
/// octovis) at the map's resolution. Voxel i is OctoMap key i + 32768 on each axis
/// (map_view.hpp), so the cells coincide; unknown voxels are left out. Throws real::Error
/// naming the file when it cannot be written.
void writeOctomap(const MapView& map, const std::filesystem::path& file);

}  // namespace real::tool
