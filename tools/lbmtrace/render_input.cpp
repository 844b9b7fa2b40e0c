#include "tools/lbmtrace/render_input.h"

#include <algorithm>
#include <span>
#include <stdexcept>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/initial_state.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace::cli {

Snapshot fill_snapshot(const Scene& scene, const std::string& volume_file, std::optional<int> step,
                       bool full_pipeline) {
    if (!volume_file.empty()) {
        // The scene's cell counts, checked before the file's own claim is allocated.
        return read_snapshot(volume_file, {scene.cells.x, scene.cells.y, scene.cells.z});
    }
    lbm::SimulationOptions options;
    options.full_pipeline = full_pipeline;
    lbm::Simulation<double> simulation(scene, options);
    simulation.advance(step.value_or(0));
    return simulation.snapshot();
}

Snapshot initial_fill_snapshot(const Scene& scene) {
    const lbm::InitialState state = lbm::rasterise_initial_state(scene);
    Snapshot s;
    s.nx = scene.cells.x;
    s.ny = scene.cells.y;
    s.nz = scene.cells.z;
    s.fill.resize(std::size_t(state.shape.interior_cells()));
    std::size_t i = 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x)
                s.fill[i++] = float(state.fill[std::size_t(state.shape.index(x, y, z))]);
    return s;
}

Snapshot resample_fill(const Snapshot& snapshot, const glm::ivec3& cells) {
    Snapshot out;
    out.nx = cells.x;
    out.ny = cells.y;
    out.nz = cells.z;
    out.fill.resize(std::size_t(cells.x) * cells.y * cells.z);
    const int n[3] = {snapshot.nx, snapshot.ny, snapshot.nz};
    const auto at = [&](int x, int y, int z) {
        return double(snapshot.fill[std::size_t(snapshot.index(x, y, z))]);
    };
    for (int k = 0; k < cells.z; ++k)
        for (int j = 0; j < cells.y; ++j)
            for (int i = 0; i < cells.x; ++i) {
                const int c[3] = {i, j, k};
                int lo[3], hi[3];
                double w[3];
                for (int a = 0; a < 3; ++a) {
                    // The new centre in the old cells' centre coordinates.
                    const double p =
                        std::clamp((c[a] + 0.5) * n[a] / cells[a] - 0.5, 0.0, double(n[a] - 1));
                    lo[a] = std::min(int(p), n[a] - 1);
                    hi[a] = std::min(lo[a] + 1, n[a] - 1);
                    w[a] = p - lo[a];
                }
                double v = 0;
                for (int corner = 0; corner < 8; ++corner) {
                    const int bx = corner & 1, by = (corner >> 1) & 1, bz = (corner >> 2) & 1;
                    const double weight =
                        (bx ? w[0] : 1 - w[0]) * (by ? w[1] : 1 - w[1]) * (bz ? w[2] : 1 - w[2]);
                    if (weight > 0)
                        v +=
                            weight * at(bx ? hi[0] : lo[0], by ? hi[1] : lo[1], bz ? hi[2] : lo[2]);
                }
                out.fill[std::size_t(out.index(i, j, k))] = float(v);
            }
    return out;
}

template <class T>
render::Volume<T> liquid_volume(const Scene& scene, const RenderSettings& settings,
                                const Snapshot& snapshot, const std::string& volume_file) {
    try {
        return render::Volume<T>(settings.volume.cells, std::span<const float>(snapshot.fill));
    } catch (const std::invalid_argument& e) {
        throw InputError(fmt::format("{}: fill grid: {}",
                                     volume_file.empty() ? scene.name : volume_file, e.what()));
    }
}

template render::Volume<float> liquid_volume(const Scene&, const RenderSettings&, const Snapshot&,
                                             const std::string&);
template render::Volume<double> liquid_volume(const Scene&, const RenderSettings&, const Snapshot&,
                                              const std::string&);

}  // namespace lbmtrace::cli
