#include "render/grid_dump.h"

#include <cmath>
#include <sstream>

#include "scene/npy.h"

namespace stepmap {

namespace {
std::string jsonNumber(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}
} // namespace

Status dumpGrid(const std::filesystem::path& folder, const reference::VoxelGrid& grid, const PropagationSettings& settings) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) return makeError(folder.string() + ": cannot create the folder: " + ec.message());
    size_t v = grid.spec.voxelCount();
    auto first = [&](const std::vector<float>& all) { return std::vector<float>(all.begin(), all.begin() + std::min(v, all.size())); };
    Status s;
    if (!(s = writeNpy(folder / "solid.npy", grid.solid, grid.spec.dims))) return s;
    if (!(s = writeNpy(folder / "surface.npy", grid.surface, grid.spec.dims))) return s;
    if (!(s = writeNpy(folder / "a.npy", grid.a, grid.spec.dims))) return s;
    if (!(s = writeNpy(folder / "w.npy", first(grid.w), grid.spec.dims))) return s;
    if (!(s = writeNpy(folder / "cost.npy", first(grid.cost), grid.spec.dims))) return s;
    std::ostringstream j;
    const GridSpec& g = grid.spec;
    j << "{\n  \"dims\": [" << g.dims.x << ", " << g.dims.y << ", " << g.dims.z << "],\n"
      << "  \"array_shape\": [" << g.dims.z << ", " << g.dims.y << ", " << g.dims.x << "],\n"
      << "  \"origin\": [" << jsonNumber(g.origin.x) << ", " << jsonNumber(g.origin.y) << ", " << jsonNumber(g.origin.z) << "],\n"
      << "  \"voxel_size\": " << jsonNumber(g.voxelSize) << ",\n"
      << "  \"cutoff\": " << jsonNumber(settings.cutoffRadiance) << ",\n"
      << "  \"cutoff_depth\": " << jsonNumber(settings.cutoffDepth()) << ",\n"
      << "  \"channels\": " << grid.channels << ",\n"
      << "  \"note\": \"arrays are indexed [z, y, x]; voxel centre = origin + (index + 0.5) * voxel_size; "
         "w beyond the cutoff holds any value >= cutoff_depth, or inf; cost is per world unit of step length\"\n}\n";
    std::string text = j.str();
    return writeFileAtomically(folder / "grid.json", text.data(), text.size());
}

} // namespace stepmap
