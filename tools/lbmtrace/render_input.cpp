#include "tools/lbmtrace/render_input.h"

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
