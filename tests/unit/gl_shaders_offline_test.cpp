// Every GL tracer entry (gpu/gl/shaders/*.comp), assembled as the renderer assembles it (header,
// the scene's defines, the parts, the entry), compiles with glslangValidator (Debian's
// glslang-tools), for scene variants that switch every part's code paths on and off. No GL
// context is needed, so a syntax error fails here with its file and line on any machine; a
// broken copy of a part shows that the check can fail and that it names the part's line.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/camera.h"
#include "common/render_settings.h"
#include "common/scene.h"
#include "gpu/gl/gl_shaders.h"
#include "gpu/trace_host.h"
#include "tests/support/cli.h"

namespace lbmtrace {
namespace {

namespace fs = std::filesystem;

struct Variant {
    const char* name;
    SurfaceMethod method;
    bool caustics, float_only, liquid;
    bool fill_texture = true;  ///< the fill as a 3D texture (FILL_TEXTURE)
};

const Variant variants[] = {
    {"trace, caustics", SurfaceMethod::trace, true, false, true},
    {"trace, caustics, float only, fill buffer", SurfaceMethod::trace, true, true, true, false},
    {"cast, no caustics", SurfaceMethod::cast, false, false, true},
    {"mesh", SurfaceMethod::mesh, false, false, true},
    {"viewspace, caustics", SurfaceMethod::viewspace, true, false, true},
    {"viewspace, float only, fill buffer", SurfaceMethod::viewspace, false, true, true, false},
    {"no liquid", SurfaceMethod::trace, false, false, false},
};

RenderSettings settings_for(const Variant& v) {
    Scene scene = load_scene(fs::path(LBMTRACE_SOURCE_DIR) / "golden" / "sphere" / "scene.json");
    if (v.caustics) {
        scene.render["caustics"] = {{"photons", 4096}, {"resolution", 64}};
    } else {
        scene.render["caustics"] = "off";
    }
    RenderSettings settings = parse_render_settings(scene);
    settings.tracer.method = v.method;
    if (v.method == SurfaceMethod::viewspace) settings.camera.samples_per_pixel = 1;
    return settings;
}

/// The header and parts of `entry` for variant `v`, with `broken` (if not empty) replacing the
/// first "walk_advance(inout Walk w)" of trace/dda.glsl.
std::vector<GlSource> program(const Variant& v, const std::string& entry,
                              const std::string& broken = "", const std::string& extra = "") {
    const RenderSettings settings = settings_for(v);
    const glm::ivec3 cells = settings.volume.cells;
    const std::vector<float> values(
        v.liquid ? std::size_t(cells.x) * cells.y * cells.z : std::size_t(0), 0.5f);
    gpu::TraceScene scene = gpu::prepare_trace_scene(settings, values, "GL");
    if (v.method == SurfaceMethod::mesh) scene.mesh_at = std::int64_t(values.size());
    std::string header = gpu::gl_trace_header();
    if (v.float_only) header += "#define LBMTRACE_FLOAT_ONLY 1\n";
    if (v.fill_texture && v.liquid) header += "#define FILL_TEXTURE 1\n";
    header += "#define LOOP_GUARD 1\n#define LOOP_LIMIT 65535\n#define LOOP_LANES 8\n" + extra;
    header +=
        gpu::trace_defines(settings, Camera(settings.camera), scene, gpu::ShaderDialect::glsl);
    std::vector<GlSource> sources{{entry + " (header)", header}};
    for (GlSource& part : gpu::gl_trace_program(entry)) {
        if (!broken.empty() && part.name == "gpu/gl/shaders/trace/dda.glsl") {
            const std::size_t at = part.text.find("walk_advance(inout Walk w)");
            part.text.replace(at, 0, broken);
        }
        sources.push_back(part);
    }
    return sources;
}

/// glslangValidator's verdict on the joined sources: exit status and log with file names.
test::CommandResult validate(const std::vector<GlSource>& sources, const fs::path& file,
                             const char* stage = "comp") {
    std::string text;
    for (const GlSource& s : sources) text += s.text.back() == '\n' ? s.text : s.text + "\n";
    std::ofstream(file) << text;
    test::CommandResult r = test::run_command(std::string(LBMTRACE_GLSLANG) + " -S " + stage + " " +
                                              test::quoted(file) + " 2>&1");
    r.output = name_shader_log(r.output, sources);
    return r;
}

class GlShadersOffline : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_TRUE(fs::exists(LBMTRACE_GLSLANG))
            << "glslangValidator not found (" << LBMTRACE_GLSLANG
            << "): tools/bootstrap installs Debian's glslang-tools";
        directory_ = fs::temp_directory_path() / ("lbmtrace_glslang_" + std::to_string(getpid()));
        fs::create_directories(directory_);
    }
    void TearDown() override { fs::remove_all(directory_); }
    fs::path directory_;
};

TEST_F(GlShadersOffline, EveryEntryCompilesForEveryVariant) {
    int compiled = 0;
    for (const Variant& v : variants)
        for (const char* entry : gpu::gl_trace_entries()) {
            const std::string e = entry;
            const bool photon_entry = e == "trace_photons.comp" || e == "record_photons.comp";
            if (photon_entry && !v.caustics) continue;  // built only with caustics
            const test::CommandResult r = validate(program(v, entry), directory_ / ("check_" + e));
            EXPECT_EQ(r.status, 0) << v.name << ", " << entry << ":\n" << r.output;
            compiled += r.status == 0;
        }
    std::printf("%d entry/variant pairs compiled with glslangValidator\n", compiled);
}

TEST_F(GlShadersOffline, EveryMeshEntryCompilesForEveryRefinementAndNormalMode) {
    int compiled = 0;
    for (const int refine : {1, 2, 4})
        for (const int smooth : {0, 1})
            for (const char* entry : gpu::gl_mesh_entries()) {
                const std::string header =
                    gpu::gl_trace_header() +
                    "#define NX 16\n#define NY 12\n#define NZ 9\n#define ISO (5.0e-01f)\n" +
                    "#define REFINE " + std::to_string(refine) + "\n#define NORMALS_SMOOTH " +
                    std::to_string(smooth) + "\n";
                std::vector<GlSource> sources{{std::string(entry) + " (header)", header}};
                for (const GlSource& part : gpu::gl_mesh_program(entry)) sources.push_back(part);
                const test::CommandResult r = validate(sources, directory_ / "mesh_check.comp");
                EXPECT_EQ(r.status, 0)
                    << entry << " refine " << refine << " smooth " << smooth << ":\n"
                    << r.output;
                compiled += r.status == 0;
            }
    std::printf("%d mesh entry/variant pairs compiled with glslangValidator\n", compiled);
}

TEST_F(GlShadersOffline, TheRasterFirstHitStagesCompileWithTheFrameThatReadsThem) {
    // The mesh method's first hits by the raster pipeline (raster/first_hits.vert, .frag), and
    // the frame entry that reads the drawn triangles (RASTER_FIRST_HITS), with the defines the
    // renderer adds (GlRenderer::Impl::choose_first_hits).
    const std::string raster =
        "#define RASTER_FIRST_HITS 1\n#define RASTER_NEAR 1.0e+00f\n#define RASTER_FAR 9.0e+01f\n";
    int compiled = 0;
    for (const Variant& v : variants) {
        if (v.method != SurfaceMethod::mesh || !v.liquid) continue;
        std::vector<GlSource> frame = program(v, "trace_frame.comp", "", raster);
        const GlSource header = frame.front();
        const std::vector<std::pair<std::vector<GlSource>, const char*>> stages{
            {frame, "comp"},
            {{header, gpu::gl_raster_vertex().front()}, "vert"},
            {{header, gpu::gl_raster_fragment().front()}, "frag"}};
        for (const auto& [sources, stage] : stages) {
            const test::CommandResult r =
                validate(sources, directory_ / (std::string("raster_check.") + stage), stage);
            EXPECT_EQ(r.status, 0) << v.name << ", " << sources.back().name << ":\n" << r.output;
            compiled += r.status == 0;
        }
    }
    std::printf("%d raster stage/variant programs compiled with glslangValidator\n", compiled);
    EXPECT_GE(compiled, 3);
}

TEST_F(GlShadersOffline, ASyntaxErrorNamesThePartAndItsLine) {
    const std::vector<GlSource> sources =
        program(variants[0], "trace_frame.comp", "this is not GLSL;\n");
    const test::CommandResult r = validate(sources, directory_ / "broken.comp");
    // The broken line's number within dda.glsl, as the file has it.
    std::string dda;
    for (const GlSource& s : sources)
        if (s.name == "gpu/gl/shaders/trace/dda.glsl") dda = s.text;
    const std::size_t at = dda.find("this is not GLSL;");
    const long line = 1 + long(std::count(dda.begin(), dda.begin() + long(at), '\n'));
    std::printf("glslangValidator on a broken dda.glsl (line %ld), exit %d:\n%s", line, r.status,
                r.output.c_str());
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("gpu/gl/shaders/trace/dda.glsl:" + std::to_string(line) + ":"),
              std::string::npos);
}

}  // namespace
}  // namespace lbmtrace
