#include "gpu/gl/gl_mesh.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common/timing.h"
#include "gpu/gl/gl_shaders.h"

namespace lbmtrace::gpu {

namespace {

/// The storage buffer bindings of gpu/gl/shaders/mesh/README.md.
enum Binding : int {
    values_binding = 0,
    base_binding = 1,
    sums_binding = 2,
    level_at_binding = 3,
    level_size_binding = 4,
    out_binding = 5,
    centres_binding = 6,
    count_table_binding = 7,
    triangle_table_binding = 8,
};

/// Entries of the count table (mesh/count_table.comp): 256 inside masks x 64 face decisions.
constexpr std::size_t count_table_entries = 256 * 64;
/// uints per case of the triangle table (mesh.glsl's MESH_TABLE_STRIDE): the loops' edges in
/// two, then a word per triangle, at most 12.
constexpr std::size_t triangle_table_stride = 2 + 12;

/// The tables are integer logic alone, the same for every volume, driver and context: the
/// first extraction of the process builds them on its device and keeps a copy; later ones
/// upload it.
std::mutex count_table_mutex;
std::vector<std::uint32_t> count_table_copy, triangle_table_copy;
double count_table_build_seconds = 0;

constexpr int group = 64;

}  // namespace

GlProgram GlMesh::program(const char* entry, bool scene_free) {
    // The sums' entries use no define: built with one fixed header, their source is the same for
    // every volume, so the driver's shader cache serves them after the first extraction.
    static const std::string fixed =
        gl_trace_header() +
        "#define NX 1\n#define NY 1\n#define NZ 1\n#define ISO (5.0e-01f)\n#define REFINE 1\n"
        "#define NORMALS_SMOOTH 0\n";
    GlProgram p = context_.compile(entry, scene_free ? fixed : header_, gl_mesh_program(entry));
    compile_seconds_ += p.build_seconds();
    return p;
}

GlMesh::GlMesh(GlContext& context, const glm::ivec3& cells, const GlBuffer& values, double iso,
               int refine, NormalMode normals)
    : context_(context), cells_(cells), values_(values) {
    if (refine != 1 && refine != 2 && refine != 4)
        throw std::invalid_argument(
            fmt::format("the GL marching cubes: refine must be 1, 2 or 4, not {}", refine));
    if (!std::isfinite(iso))
        throw std::invalid_argument("the GL marching cubes: the iso value must be finite");
    header_ =
        gl_trace_header() +
        fmt::format(
            "#define NX {}\n#define NY {}\n#define NZ {}\n#define ISO ({:.9e}f)\n"
            "#define REFINE {}\n#define NORMALS_SMOOTH {}\n",
            cells.x, cells.y, cells.z, float(iso), refine, int(normals == NormalMode::smooth));
    const GlProgram count = program("mesh/count_triangles.comp");
    load_count_table();
    const GlProgram sum_base = program("mesh/sum_base.comp", true);
    const GlProgram sum_level = program("mesh/sum_level.comp", true);
    // write()'s too: the extraction's seconds hold no compile (the reference has none).
    ranges_ = program("mesh/dual_cell_ranges.comp");
    write_ = program("mesh/write_triangles.comp");
    Stopwatch watch;

    // Level 0: one count per sub-cell; then sums of 8 up to a single entry.
    const std::int64_t sub = std::int64_t(refine) * refine * refine;
    const PyramidLayout pyramid = pyramid_layout(dual_cells() * sub);
    const std::vector<std::int64_t>&size = pyramid.size, &at = pyramid.at;
    const std::int64_t sums = pyramid.sums;
    levels_ = int(size.size());
    // Four counts a uint from refine 2 on (mesh.glsl's MESH_BASE_PACKED), one below.
    const bool packed = sub >= 8;
    base_ =
        context_.allocate_unset(std::size_t(packed ? size[0] / 4 : size[0]) * sizeof(std::uint32_t),
                                "the mesh's sub-cell counts");
    sums_ =
        context_.allocate_unset(std::size_t(sums) * sizeof(std::uint32_t), "the mesh's pyramid");
    level_at_ = context_.allocate(at.size() * sizeof(std::int64_t), "the pyramid's offsets");
    level_size_ = context_.allocate(size.size() * sizeof(std::int64_t), "the pyramid's sizes");
    context_.write(level_at_, at.data(), at.size() * sizeof(std::int64_t));
    context_.write(level_size_, size.data(), size.size() * sizeof(std::int64_t));
    context_.bind(values_, values_binding);
    context_.bind(base_, base_binding);
    context_.bind(sums_, sums_binding);
    context_.bind(level_at_, level_at_binding);
    context_.bind(level_size_, level_size_binding);
    context_.bind(count_table_, count_table_binding);

    context_.run(count, {groups_for(cells.x + 1, 4), groups_for(cells.y + 1, 4),
                         groups_for(cells.z + 1, 4)});
    context_.uniform(sum_base, 0, std::int64_t(size[0]));
    context_.uniform(sum_base, 1, std::int64_t(at[1]));
    context_.uniform(sum_base, 2, std::int32_t(packed));
    context_.run(sum_base, {groups_for(size[1], group), 1, 1});
    for (int l = 2; l < levels_; ++l) {
        context_.uniform(sum_level, 0, std::int64_t(at[std::size_t(l - 1)]));
        context_.uniform(sum_level, 1, std::int64_t(size[std::size_t(l - 1)]));
        context_.uniform(sum_level, 2, std::int64_t(at[std::size_t(l)]));
        context_.run(sum_level, {groups_for(size[std::size_t(l)], group), 1, 1});
    }
    std::uint32_t top = 0;
    context_.read(sums_, &top, sizeof(top), std::size_t(at.back()) * sizeof(std::uint32_t));
    triangles_ = top;
    pyramid_seconds_ = watch.seconds();
}

void GlMesh::load_count_table() {
    const std::size_t count_bytes = count_table_entries * sizeof(std::uint32_t);
    const std::size_t triangle_bytes = count_bytes * triangle_table_stride;
    count_table_ = context_.allocate(count_bytes, "the mesh's count table");
    triangle_table_ = context_.allocate(triangle_bytes, "the mesh's triangle table");
    const std::lock_guard<std::mutex> lock(count_table_mutex);
    if (!count_table_copy.empty()) {
        context_.write(count_table_, count_table_copy.data(), count_bytes);
        context_.write(triangle_table_, triangle_table_copy.data(), triangle_bytes);
        return;
    }
    const GlProgram build = program("mesh/count_table.comp", true);
    Stopwatch table;
    context_.bind(count_table_, count_table_binding);
    context_.bind(triangle_table_, triangle_table_binding);
    context_.run(build, {groups_for(count_table_entries, group), 1, 1});
    std::vector<std::uint32_t> counts(count_table_entries);
    std::vector<std::uint32_t> triangles(count_table_entries * triangle_table_stride);
    context_.read(count_table_, counts.data(), count_bytes);
    context_.read(triangle_table_, triangles.data(), triangle_bytes);
    count_table_copy = std::move(counts);
    triangle_table_copy = std::move(triangles);
    count_table_build_seconds = table.seconds();
}

std::int64_t GlMesh::dual_cells() const {
    return std::int64_t(cells_.x + 1) * (cells_.y + 1) * (cells_.z + 1);
}

std::int64_t GlMesh::write(GlBuffer& out, std::int64_t cells_at, std::int64_t triangles_at) {
    const GlProgram& ranges = *ranges_;
    context_.bind(values_, values_binding);
    context_.bind(base_, base_binding);
    context_.bind(sums_, sums_binding);
    context_.bind(level_at_, level_at_binding);
    context_.bind(level_size_, level_size_binding);
    context_.bind(out, out_binding);
    context_.uniform(ranges, 0, std::int32_t(levels_));
    context_.uniform(ranges, 1, std::int64_t(cells_at));
    context_.run(ranges, {groups_for(dual_cells(), group), 1, 1});
    GlBuffer centres = context_.allocate(sizeof(std::uint32_t), "the mesh's centre count");
    if (triangles_ > 0) {
        const GlProgram& write = *write_;
        context_.bind(centres, centres_binding);
        context_.bind(triangle_table_, triangle_table_binding);
        context_.uniform(write, 0, std::int32_t(levels_));
        context_.uniform(write, 1, std::uint32_t(triangles_));
        context_.uniform(write, 2, std::int64_t(triangles_at));
        context_.run(write, {groups_for(triangles_, group), 1, 1});
    }
    std::uint32_t made = 0;
    context_.read(centres, &made, sizeof(made));
    return made;
}

double gl_count_table_seconds() {
    const std::lock_guard<std::mutex> lock(count_table_mutex);
    return count_table_build_seconds;
}

MeshSoup extract_gl_mesh_soup(GlContext& context, const glm::ivec3& cells,
                              std::span<const float> values, double iso, int refine,
                              NormalMode normals) {
    GlBuffer volume =
        context.allocate(std::max<std::size_t>(values.size(), 1) * sizeof(float), "the volume");
    if (!values.empty()) context.write(volume, values.data(), values.size() * sizeof(float));
    GlMesh mesh(context, cells, volume, iso, refine, normals);
    Stopwatch watch;
    const std::int64_t dual = mesh.dual_cells(), triangles = mesh.triangles();
    const std::int64_t floats = 2 * dual + mesh_triangle_floats * triangles;
    GlBuffer out = context.allocate_unset(std::size_t(floats) * sizeof(float), "the mesh");
    const std::int64_t centres = mesh.write(out, 0, 2 * dual);
    context.finish();
    const double seconds = mesh.pyramid_seconds() + watch.seconds();
    std::vector<float> host(static_cast<std::size_t>(floats));
    context.read(out, host.data(), host.size() * sizeof(float));
    MeshSoup soup = decode_mesh_soup(host, dual, triangles);
    soup.centre_vertices = centres;
    soup.seconds = seconds;
    return soup;
}

}  // namespace lbmtrace::gpu
