#include "tools/lbmtrace/render_input.h"

#include <span>
#include <stdexcept>

#include <fmt/format.h>

#include "common/errors.h"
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
