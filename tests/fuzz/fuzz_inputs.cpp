#include "tests/fuzz/fuzz_inputs.h"

#include <array>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "common/image_compare.h"
#include "common/image_io.h"
#include "common/memory_estimate.h"
#include "common/plausibility.h"
#include "common/ray_log.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "common/vdb_io.h"
#include "tools/lbmtrace/user_grid.h"

namespace lbmtrace::fuzz {

void read_scene_input(const std::filesystem::path& file) {
    const Scene scene = load_scene(file);
    const RenderSettings settings = parse_render_settings(scene);
    MemoryEstimate memory;
    add_lattice(memory, scene, 8);
    add_snapshot(memory, scene);
    add_render(memory, scene, settings, 8);
    (void)memory.describe();
    (void)plausible_range(scene).describe();
    // Everything the loader accepted must survive the round trips its writers promise.
    const nlohmann::json document = scene_to_json(scene);
    Scene again;
    try {
        again = parse_scene(document, scene.name);
    } catch (const InputError& e) {
        throw std::logic_error(
            fmt::format("scene_to_json wrote a scene that does not parse "
                        "again: {}\n{}",
                        e.what(), document.dump()));
    }
    again.render = render_settings_to_json(settings);
    try {
        (void)parse_render_settings(again);
    } catch (const InputError& e) {
        throw std::logic_error(
            fmt::format("render_settings_to_json wrote settings that do not "
                        "parse again: {}\n{}",
                        e.what(), again.render.dump()));
    }
}

void read_image_input(const std::filesystem::path& file) {
    const Image image = read_image(file);
    (void)compare_images(image, image, CompareOptions{}, file.string(), file.string());
}

void read_ray_log_input(std::string_view text) {
    while (!text.empty()) {
        const std::size_t end = text.find('\n');
        const std::string_view line = text.substr(0, end);
        text = end == text.npos ? std::string_view() : text.substr(end + 1);
        RayEvent event;
        try {
            event = parse_ray_event_json(line);
        } catch (const std::invalid_argument&) {
            continue;  // the parser's answer to a line that is not an event
        }
        const std::string written = ray_event_json(event);
        if (ray_event_json(parse_ray_event_json(written)) != written) {
            throw std::logic_error("a ray event does not survive ray_event_json: " + written);
        }
        (void)format_ray_event(event);
    }
}

void read_vdb_input(const std::filesystem::path& file) {
    std::exception_ptr first_error;
    int accepted = 0;
    const auto attempt = [&](auto&& read) {
        try {
            read();
            ++accepted;
        } catch (const InputError&) {
            if (!first_error) first_error = std::current_exception();
        }
    };
    // `render --volume` for a 4^3 scene (the seeds' cube) and for dam_a16 (corpus/snapshot/).
    for (const std::array<int, 3>& cells : {std::array{4, 4, 4}, std::array{192, 40, 1}}) {
        attempt([&] { (void)read_snapshot(file, cells); });
    }
    std::vector<GridSummary> grids;
    attempt([&] { grids = list_grids(file); });
    static const Scene scene = parse_scene(
        nlohmann::json::parse(R"({"name": "fuzz", "domain": {"cells": [16, 16, 16]}})"), "fuzz");
    // A few grids: each read is a process of its own. read_user_grid reads through
    // read_float_grid, which refuses the non-scalar ones.
    for (std::size_t n = 0; n < grids.size() && n < 3; ++n) {
        attempt([&] { (void)cli::read_user_grid(scene, file.string(), grids[n].name, 0.5); });
    }
    if (accepted == 0 && first_error) std::rethrow_exception(first_error);
}

}  // namespace lbmtrace::fuzz
