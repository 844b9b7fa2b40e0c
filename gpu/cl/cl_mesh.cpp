#include "gpu/cl/cl_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "common/timing.h"

namespace lbmtrace {
namespace cl_sources {
extern const char* const mesh_source;
}

namespace gpu {

namespace {

constexpr std::size_t group = 64;

std::size_t round_up(std::int64_t n) {
    return (std::size_t(n) + group - 1) / group * group;
}

}  // namespace

ClMesh::ClMesh(ClContext& context, const glm::ivec3& cells, const ClBuffer& values, double iso,
               int refine, NormalMode normals)
    : context_(context), cells_(cells), values_(values) {
    if (refine != 1 && refine != 2 && refine != 4)
        throw std::invalid_argument(
            fmt::format("the OpenCL marching cubes: refine must be 1, 2 or 4, not {}", refine));
    if (!std::isfinite(iso))
        throw std::invalid_argument("the OpenCL marching cubes: the iso value must be finite");
    const std::string defines = fmt::format(
        "#define NX {}\n#define NY {}\n#define NZ {}\n#define ISO ({:.9e}f)\n"
        "#define REFINE {}\n#define NORMALS_SMOOTH {}\n",
        cells.x, cells.y, cells.z, float(iso), refine, int(normals == NormalMode::smooth));
    program_ =
        context_.build("mesh.cl", defines + "#line 1 \"mesh.cl\"\n" + cl_sources::mesh_source,
                       "-cl-std=CL1.2 -cl-fp32-correctly-rounded-divide-sqrt");
    Stopwatch watch;

    // Level 0: one count per sub-cell; then sums of 8 up to a single entry.
    const std::int64_t sub = std::int64_t(refine) * refine * refine;
    const PyramidLayout pyramid = pyramid_layout(dual_cells() * sub);
    const std::vector<std::int64_t>&size = pyramid.size, &at = pyramid.at;
    const std::int64_t sums = pyramid.sums;
    levels_ = int(size.size());
    base_ = context_.allocate(std::size_t(size[0]), "the mesh's sub-cell counts");
    sums_ = context_.allocate(std::size_t(sums) * sizeof(std::uint32_t), "the mesh's pyramid");
    level_at_ = context_.allocate(at.size() * sizeof(std::int64_t), "the pyramid's offsets");
    level_size_ = context_.allocate(size.size() * sizeof(std::int64_t), "the pyramid's sizes");
    context_.write(level_at_, at.data(), at.size() * sizeof(std::int64_t));
    context_.write(level_size_, size.data(), size.size() * sizeof(std::int64_t));

    ClKernel count = context_.kernel(program_, "count_triangles");
    count.set_arg(0, values_);
    count.set_arg(1, base_);
    context_.run(count,
                 {std::size_t(cells.x + 1), std::size_t(cells.y + 1), std::size_t(cells.z + 1)},
                 {0, 0, 0});
    ClKernel sum_base = context_.kernel(program_, "sum_base");
    sum_base.set_arg(0, base_);
    sum_base.set_arg(1, std::int64_t(size[0]));
    sum_base.set_arg(2, sums_);
    sum_base.set_arg(3, std::int64_t(at[1]));
    context_.run(sum_base, {round_up(size[1]), 1, 1}, {group, 1, 1});
    ClKernel sum_level = context_.kernel(program_, "sum_level");
    sum_level.set_arg(0, sums_);
    for (int l = 2; l < levels_; ++l) {
        sum_level.set_arg(1, std::int64_t(at[std::size_t(l - 1)]));
        sum_level.set_arg(2, std::int64_t(size[std::size_t(l - 1)]));
        sum_level.set_arg(3, std::int64_t(at[std::size_t(l)]));
        context_.run(sum_level, {round_up(size[std::size_t(l)]), 1, 1}, {group, 1, 1});
    }
    std::uint32_t top = 0;
    context_.read(sums_, &top, sizeof(top), std::size_t(at.back()) * sizeof(std::uint32_t));
    triangles_ = top;
    pyramid_seconds_ = watch.seconds();
}

std::int64_t ClMesh::dual_cells() const {
    return std::int64_t(cells_.x + 1) * (cells_.y + 1) * (cells_.z + 1);
}

std::int64_t ClMesh::write(ClBuffer& out, std::int64_t cells_at, std::int64_t triangles_at) {
    ClKernel ranges = context_.kernel(program_, "dual_cell_ranges");
    ranges.set_arg(0, base_);
    ranges.set_arg(1, sums_);
    ranges.set_arg(2, level_at_);
    ranges.set_arg(3, level_size_);
    ranges.set_arg(4, std::int32_t(levels_));
    ranges.set_arg(5, out);
    ranges.set_arg(6, std::int64_t(cells_at));
    context_.run(ranges, {round_up(dual_cells()), 1, 1}, {group, 1, 1});
    ClBuffer centres = context_.allocate(sizeof(std::uint32_t), "the mesh's centre count");
    if (triangles_ > 0) {
        ClKernel write = context_.kernel(program_, "write_triangles");
        write.set_arg(0, values_);
        write.set_arg(1, base_);
        write.set_arg(2, sums_);
        write.set_arg(3, level_at_);
        write.set_arg(4, level_size_);
        write.set_arg(5, std::int32_t(levels_));
        write.set_arg(6, std::uint32_t(triangles_));
        write.set_arg(7, out);
        write.set_arg(8, std::int64_t(triangles_at));
        write.set_arg(9, centres);
        context_.run(write, {round_up(triangles_), 1, 1}, {group, 1, 1});
    }
    std::uint32_t made = 0;
    context_.read(centres, &made, sizeof(made));
    return made;
}

MeshSoup extract_mesh_soup(ClContext& context, const glm::ivec3& cells,
                           std::span<const float> values, double iso, int refine,
                           NormalMode normals) {
    ClBuffer volume =
        context.allocate(std::max<std::size_t>(values.size(), 1) * sizeof(float), "the volume");
    if (!values.empty()) context.write(volume, values.data(), values.size() * sizeof(float));
    context.finish();
    ClMesh mesh(context, cells, volume, iso, refine, normals);
    Stopwatch watch;
    const std::int64_t dual = mesh.dual_cells(), triangles = mesh.triangles();
    const std::int64_t floats = 2 * dual + mesh_triangle_floats * triangles;
    ClBuffer out = context.allocate(std::size_t(floats) * sizeof(float), "the mesh");
    MeshSoup soup;
    soup.centre_vertices = mesh.write(out, 0, 2 * dual);
    soup.seconds = mesh.pyramid_seconds() + watch.seconds();
    std::vector<float> host(static_cast<std::size_t>(floats));
    context.read(out, host.data(), host.size() * sizeof(float));
    MeshSoup decoded = decode_mesh_soup(host, dual, triangles);
    decoded.centre_vertices = soup.centre_vertices;
    decoded.seconds = soup.seconds;
    return decoded;
}

}  // namespace gpu
}  // namespace lbmtrace
