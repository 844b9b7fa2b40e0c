#include "gpu/gl/gl_shaders.h"

#include <stdexcept>

#include <fmt/format.h>

namespace lbmtrace::gpu {

namespace {

constexpr const char* trace_parts[] = {"trace/base.glsl",
                                       "trace/volume.glsl",
                                       "trace/dda.glsl",
                                       "trace/cubic_root.glsl",
                                       "trace/ray_log.glsl",
                                       "trace/mesh_intersect.glsl",
                                       "trace/surface_methods.glsl",
                                       "trace/floor_boxes.glsl",
                                       "trace/scene.glsl",
                                       "trace/optics.glsl",
                                       "trace/shading.glsl",
                                       "trace/tracer.glsl",
                                       "trace/camera.glsl",
                                       "trace/photons.glsl",
                                       "trace/viewspace.glsl"};

constexpr const char* trace_entries[] = {
    "build_min_max.comp", "build_candidates.comp", "trace_frame.comp",      "record_ray.comp",
    "trace_photons.comp", "record_photons.comp",   "viewspace_layers.comp", "viewspace_frame.comp"};

constexpr const char* mesh_entries[] = {"mesh/count_table.comp",      "mesh/count_triangles.comp",
                                        "mesh/sum_base.comp",         "mesh/sum_level.comp",
                                        "mesh/dual_cell_ranges.comp", "mesh/write_triangles.comp"};

const ShaderFile& embedded(std::string_view path) {
    for (const ShaderFile& file : gl_shader_files()) {
        if (path == file.path) return file;
    }
    throw std::logic_error(fmt::format("gpu/gl/shaders/{} is not embedded in this build", path));
}

}  // namespace

std::span<const char* const> gl_trace_parts() {
    return trace_parts;
}

std::span<const char* const> gl_trace_entries() {
    return trace_entries;
}

std::vector<GlSource> gl_trace_program(std::string_view entry) {
    std::vector<GlSource> sources;
    for (const char* part : trace_parts) {
        sources.push_back({fmt::format("gpu/gl/shaders/{}", part), embedded(part).text});
    }
    sources.push_back({fmt::format("gpu/gl/shaders/{}", entry), embedded(entry).text});
    return sources;
}

std::vector<GlSource> gl_mesh_program(std::string_view entry) {
    return {{"gpu/gl/shaders/mesh/mesh.glsl", embedded("mesh/mesh.glsl").text},
            {fmt::format("gpu/gl/shaders/{}", entry), embedded(entry).text}};
}

std::vector<GlSource> gl_raster_vertex() {
    return {{"gpu/gl/shaders/raster/first_hits.vert", embedded("raster/first_hits.vert").text}};
}

std::vector<GlSource> gl_raster_fragment() {
    return {{"gpu/gl/shaders/raster/first_hits.frag", embedded("raster/first_hits.frag").text}};
}

std::span<const char* const> gl_mesh_entries() {
    return mesh_entries;
}

std::string gl_trace_header() {
    // int64: the photon indices and the caustic map's 64-bit fixed-point words, as the OpenCL
    // program's long and ulong.
    return "#version 450\n#extension GL_ARB_gpu_shader_int64 : enable\n";
}

}  // namespace lbmtrace::gpu
