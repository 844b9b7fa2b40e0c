#pragma once
// The port's marching cubes (gpu/cl/kernels/mesh.cl): the iso-surface of a volume's trilinear
// interpolant that marching_cubes.h specifies, extracted on the device as a HistoPyramid and
// written as a triangle soup ordered by dual cell, for the tracer's mesh method.
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "common/render_settings.h"  // NormalMode
#include "gpu/cl/opencl_adapter.h"
#include "gpu/trace_host.h"  // mesh_triangle_floats, MeshSoup

namespace lbmtrace::gpu {

/// One extraction: the pyramid is built by the constructor (so the triangle count is known
/// before the caller allocates the output), the triangles are written by write().
class ClMesh {
  public:
    /// `values` holds the nx*ny*nz fill levels (x fastest) on the device. Throws
    /// std::invalid_argument for a refine other than 1, 2 or 4 or a non-finite iso, and
    /// std::runtime_error with the build log when the kernels do not compile.
    ClMesh(ClContext& context, const glm::ivec3& cells, const ClBuffer& values, double iso,
           int refine, NormalMode normals);

    /// Dual cells (-1..n-1 per axis, x fastest): (nx + 1)(ny + 1)(nz + 1).
    std::int64_t dual_cells() const;
    /// The pyramid's top: the number of triangles write() writes.
    std::int64_t triangles() const { return triangles_; }

    /// Writes into `out` (floats): from `cells_at`, per dual cell its first triangle and its
    /// count (two ints by their bits); from `triangles_at`, the triangles
    /// (mesh_triangle_floats each), counter-clockwise seen from outside. Returns the number of
    /// loop-centre vertices made.
    std::int64_t write(ClBuffer& out, std::int64_t cells_at, std::int64_t triangles_at);

    /// Seconds of the OpenCL compiler, and of the counts and sums (the constructor's rest).
    double compile_seconds() const { return program_.build_seconds(); }
    double pyramid_seconds() const { return pyramid_seconds_; }

  private:
    ClContext& context_;
    glm::ivec3 cells_;
    ClBuffer values_;
    ClProgram program_;
    ClBuffer base_, sums_, level_at_, level_size_;
    int levels_ = 0;
    std::int64_t triangles_ = 0;
    double pyramid_seconds_ = 0;
};

/// Extracts on `context` and reads the result back.
MeshSoup extract_mesh_soup(ClContext& context, const glm::ivec3& cells,
                           std::span<const float> values, double iso, int refine,
                           NormalMode normals);

}  // namespace lbmtrace::gpu
