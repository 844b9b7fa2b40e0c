#pragma once
// The GL port's marching cubes (gpu/gl/shaders/mesh/, a GLSL translation of the OpenCL port's
// gpu/cl/kernels/mesh.cl): the iso-surface of a volume's trilinear interpolant that
// marching_cubes.h specifies, extracted in compute shaders as a HistoPyramid and written as the
// same triangle soup, ordered by dual cell, for the tracer's mesh method.
#include <cstdint>
#include <optional>
#include <span>

#include <glm/vec3.hpp>

#include "common/render_settings.h"  // NormalMode
#include "gpu/gl/gl_adapter.h"
#include "gpu/trace_host.h"  // mesh_triangle_floats, MeshSoup

namespace lbmtrace::gpu {

/// One extraction: the pyramid is built by the constructor (so the triangle count is known
/// before the caller allocates the output), the triangles are written by write().
class GlMesh {
  public:
    /// `values` holds the nx*ny*nz fill levels (x fastest) on the device. Throws
    /// std::invalid_argument for a refine other than 1, 2 or 4 or a non-finite iso, and
    /// std::runtime_error with the named log when a shader does not compile.
    GlMesh(GlContext& context, const glm::ivec3& cells, const GlBuffer& values, double iso,
           int refine, NormalMode normals);

    /// Dual cells (-1..n-1 per axis, x fastest): (nx + 1)(ny + 1)(nz + 1).
    std::int64_t dual_cells() const;
    /// The pyramid's top: the number of triangles write() writes.
    std::int64_t triangles() const { return triangles_; }

    /// Writes into `out` (floats) as ClMesh::write does; returns the loop-centre vertices made.
    std::int64_t write(GlBuffer& out, std::int64_t cells_at, std::int64_t triangles_at);

    /// Seconds of the driver's compiles, and of the counts and sums (the constructor's rest).
    double compile_seconds() const { return compile_seconds_; }
    double pyramid_seconds() const { return pyramid_seconds_; }

  private:
    /// `scene_free`: an entry that uses none of the volume's defines (the sums).
    GlProgram program(const char* entry, bool scene_free = false);
    /// The count and triangle tables into count_table_ and triangle_table_: built on this
    /// device by the process's first extraction (outside the pyramid's seconds;
    /// gl_count_table_seconds), uploaded after that.
    void load_count_table();

    GlContext& context_;
    glm::ivec3 cells_;
    GlBuffer values_;
    std::string header_;
    GlBuffer base_, sums_, level_at_, level_size_, count_table_, triangle_table_;
    /// write()'s programs, compiled with the others before the pyramid's seconds start.
    std::optional<GlProgram> ranges_, write_;
    int levels_ = 0;
    std::int64_t triangles_ = 0;
    double compile_seconds_ = 0, pyramid_seconds_ = 0;
};

/// How long this process's first extraction took to build the count and triangle tables (their
/// dispatch and read-back, mesh/count_table.comp); 0 before any.
double gl_count_table_seconds();

/// Extracts on `context` and reads the result back.
MeshSoup extract_gl_mesh_soup(GlContext& context, const glm::ivec3& cells,
                              std::span<const float> values, double iso, int refine,
                              NormalMode normals);

}  // namespace lbmtrace::gpu
