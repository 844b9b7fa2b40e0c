#pragma once
// What each fuzz target does with one input, shared with the unit test that runs every corpus
// file in the normal build (tests/unit/fuzz_corpus_test.cpp). Each function takes the input the
// way the command line does and calls the same entry points; bad input ends in the parser's
// own error type (InputError, or std::invalid_argument for a ray-log line), and anything else
// that escapes is a finding.
#include <filesystem>
#include <string_view>

namespace lbmtrace::fuzz {

/// `lbmtrace render SCENE` up to the first frame: load_scene, parse_render_settings, the
/// memory estimate and the plausible flow range; then the scene written back with
/// scene_to_json must parse again (std::logic_error if it does not).
void read_scene_input(const std::filesystem::path& file);

/// `lbmtrace diff A A`: read_image and compare_images of the image with itself.
void read_image_input(const std::filesystem::path& file);

/// Each line of a `lbmtrace ray --json` log through parse_ray_event_json; an event that parses
/// must come back the same through ray_event_json (std::logic_error if it does not).
void read_ray_log_input(std::string_view text);

/// Every reader of VDB files the command line uses: read_snapshot as `render --volume` calls it
/// (for a 4^3 scene and for dam_a16's 192 x 40 x 1), list_grids, and the first three grids
/// listed through `render --grid`'s read_user_grid (read_float_grid, then placed on a 16^3
/// scene). Each read is tried on
/// its own, so one refused read does not hide the next; the first InputError is thrown after
/// all ran, when none of them read the file.
void read_vdb_input(const std::filesystem::path& file);

}  // namespace lbmtrace::fuzz
