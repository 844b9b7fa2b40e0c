#pragma once
// The GL shaders, embedded at build time from gpu/gl/shaders/ (gpu/CMakeLists.txt), and the
// programs made of them: each compute program is its library parts in a fixed order and then one
// entry file with `main`.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gpu/gl/gl_adapter.h"

namespace lbmtrace::gpu {

/// One embedded file: its path under gpu/gl/shaders/ and its text.
struct ShaderFile {
    const char* path;
    const char* text;
};

/// Every embedded file, sorted by path.
std::span<const ShaderFile> gl_shader_files();

/// The tracer's library parts under gpu/gl/shaders/trace/, each after the parts it uses (the
/// order of the OpenCL program's parts).
std::span<const char* const> gl_trace_parts();

/// The tracer's entries (compute shaders with `main`) under gpu/gl/shaders/.
std::span<const char* const> gl_trace_entries();

/// The sources of the tracer program ending in `entry` (one of gl_trace_entries()), named
/// "gpu/gl/shaders/<path>" for compile errors; std::logic_error if a file is not embedded.
std::vector<GlSource> gl_trace_program(std::string_view entry);

/// The sources of the marching cubes program ending in `entry` (under gpu/gl/shaders/, e.g.
/// "mesh/count_triangles.comp"): mesh/mesh.glsl, then the entry.
std::vector<GlSource> gl_mesh_program(std::string_view entry);

/// The mesh program's entries, in the order they run.
std::span<const char* const> gl_mesh_entries();

/// The sources of the raster pipeline's first-hit pass for the mesh method: the vertex and the
/// fragment stage (gpu/gl/shaders/raster/first_hits.vert, .frag).
std::vector<GlSource> gl_raster_vertex();
std::vector<GlSource> gl_raster_fragment();

/// The `#version` line and extensions every tracer entry starts with (the defines follow).
std::string gl_trace_header();

}  // namespace lbmtrace::gpu
