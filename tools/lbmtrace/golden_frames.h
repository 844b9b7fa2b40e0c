#pragma once
// What the golden frames are (golden/<scene>/, cmd_golden.cpp): the scenes and their steps, the
// four kinds of frame and the render settings of each, shared by `golden` and the OpenCL
// cross-validation, so both render exactly the frames meta.json lists.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/render_settings.h"
#include "common/scene.h"

namespace lbmtrace::cli {

struct GoldenScene {
    std::string name;
    std::vector<int> steps;
};

/// The golden scenes and the steps whose volumes they keep.
const std::vector<GoldenScene>& golden_scenes();

struct FrameKind {
    std::string name;
    SurfaceMethod method;
    int samples;
    bool caustics;
};

/// trace (one sample, caustics), cast (1/4 cell), mesh (refine 1) and look (trace, 4 samples,
/// caustics).
const std::vector<FrameKind>& frame_kinds();
/// The kind `name`; InputError naming `meta` (the file that asked) when there is none.
const FrameKind& frame_kind_named(const std::string& name, const std::filesystem::path& meta);

/// The caustic map of golden frames whose scene does not set caustics itself: 2^19 photons on a
/// map of 256 texels along the board, so 256 x 256 frames show little photon noise.
inline constexpr std::int64_t golden_photons = std::int64_t{1} << 19;
inline constexpr int golden_caustic_resolution = 256;
inline constexpr double golden_cast_step = 0.25;

/// The scene's render settings for one kind of golden frame.
RenderSettings golden_frame_settings(const Scene& scene, const FrameKind& kind);

}  // namespace lbmtrace::cli
