#include "render/grid_dump.h"

#include "scene/json_output.h"
#include "scene/npy.h"

namespace stepmap {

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
    const GridSpec& g = grid.spec;
    const nlohmann::ordered_json doc = {
        {"dims", {g.dims.x, g.dims.y, g.dims.z}},
        {"array_shape", {g.dims.z, g.dims.y, g.dims.x}},
        {"origin", jsonNumbers(g.origin)},
        {"voxel_size", jsonNumber(g.voxelSize)},
        {"cutoff", jsonNumber(settings.cutoffRadiance)},
        {"cutoff_depth", jsonNumber(settings.cutoffDepth())},
        {"channels", grid.channels},
        {"note", "arrays are indexed [z, y, x]; voxel centre = origin + (index + 0.5) * voxel_size; "
                 "w beyond the cutoff holds any value >= cutoff_depth, or inf; cost is per world unit of step length"}};
    return writeJsonFile(folder / "grid.json", doc);
}

} // namespace stepmap
