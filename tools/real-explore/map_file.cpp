#include "real-explore/map_file.hpp"

#include <fstream>

#include <octomap/OcTree.h>

#include "real/core/error.hpp"

namespace real::tool {

void writeOctomap(const MapView& map, const std::filesystem::path& file) {
  octomap::OcTree tree(map.resolution());
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  constexpr int kKeyOffset = 32768;  // octomap's tree_max_val for the default 16 levels
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Occupancy state = map.occupancy(VoxelIndex(x, y, z));
        if (state == Occupancy::Unknown) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(x + kKeyOffset),
                                     static_cast<octomap::key_type>(y + kKeyOffset),
                                     static_cast<octomap::key_type>(z + kKeyOffset));
        // Clamped log-odds: the file states what the map knows, not one sensor hit.
        tree.updateNode(key, state == Occupancy::Occupied ? tree.getClampingThresMaxLog()
                                                          : tree.getClampingThresMinLog(),
                        /*lazy_eval=*/true);
      }
    }
  }
  tree.updateInnerOccupancy();
  tree.toMaxLikelihood();
  tree.prune();
  // OcTree::writeBinary() would do the same but prints " done." to stderr (Debian builds the
  // library with debug output), so the header of the .bt format is written here, followed by
  // the tree's own binary node stream.
  std::ofstream out(file, std::ios::binary);
  out.precision(17);
  out << "# Octomap OcTree binary file\n# written by real-explore\nid " << tree.getTreeType() << "\nsize "
      << tree.size() << "\nres " << tree.getResolution() << "\ndata\n";
  tree.writeBinaryData(out);
  if (!out || !out.flush()) throw Error("cannot write '" + file.string() + "'");
}

}  // namespace real::tool
