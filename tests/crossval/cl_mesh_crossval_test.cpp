// The ports' marching cubes on the device (gpu/cl/cl_mesh.h, mesh.cl; gpu/gl/gl_mesh.h,
// shaders/mesh/) against the reference's
// (reference/render/marching_cubes.h), on the same float volumes:
// - a sphere, two spheres a fraction of a cell apart, a drop_splash-like field (pool, drop,
//   droplets) and random values on a small grid (ambiguous faces, loop-centre vertices), for
//   refine 1, 2, 4 and both normal modes: the same triangle count and centre-vertex count, and
//   every port triangle matched by its own reference triangle, per dual cell, its vertices within
//   1e-5 cells under a rotation that keeps the winding, its vertex normals within a float noise
//   bound;
// - the extraction's time on a 128^3 drop_splash-like field against the reference's;
// - every golden volume at refine 1, the same checks.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gpu/cl/cl_mesh.h"
#include "gpu/cl/opencl_adapter.h"
#include "gpu/gl/gl_mesh.h"
#include "reference/render/marching_cubes.h"
#include "tests/crossval/gpu_render_checks.h"

namespace lbmtrace {
namespace {

using render::Volume;

/// Vertices of matched triangles: within this of each other (cells), as the brief sets it.
constexpr double vertex_bound = 1e-5;
/// Vertex normals: unit vectors that both sides compute in float from the same formulas at the
/// same positions, so they agree to float rounding. The noise floor of that rounding, measured:
/// the smooth normal of a vertex on a dual-cell face, evaluated in the cell on the other side
/// (the same blend by other operations), differs by up to 2.6e-7; 1e-6 is about 4x that (and 16
/// float ulps of 1). Measured here: 0 (the same bits).
constexpr double normal_bound = 1e-6;

Volume<float> field_volume(const glm::ivec3& cells, auto&& fill) {
    std::vector<float> values;
    for (int k = 0; k < cells.z; ++k)
        for (int j = 0; j < cells.y; ++j)
            for (int i = 0; i < cells.x; ++i)
                values.push_back(float(std::clamp(fill(glm::dvec3(i, j, k) + 0.5), 0.0, 1.0)));
    return Volume<float>(cells, values);
}

double sphere(const glm::dvec3& p, const glm::dvec3& c, double r) {
    return 0.5 - (glm::length(p - c) - r);
}

/// marching_cubes_test.cpp's ExtractionTimes field: a pool, a drop and six droplets, scaled
/// from 64^3.
Volume<float> splash_volume(int n) {
    const double s = n / 64.0;
    return field_volume(glm::ivec3(n), [&](const glm::dvec3& p) {
        double f = 0.5 - (p.y - 18 * s);
        f = std::max(f, sphere(p, glm::dvec3(32, 40, 30) * s, 9 * s));
        for (int d = 0; d < 6; ++d)
            f = std::max(f, sphere(p, glm::dvec3(12 + 8 * d, 28 + d, 44) * s, (0.6 + 0.3 * d) * s));
        return f;
    });
}

struct Field {
    std::string name;
    Volume<float> volume;
};

std::vector<Field> fields() {
    std::vector<Field> out;
    out.push_back({"sphere", field_volume(glm::ivec3(24), [](const glm::dvec3& p) {
                       return sphere(p, glm::dvec3(12.3, 11.7, 12.1), 7.0);
                   })});
    // Two radius-5 spheres whose surfaces are 0.4 cells apart: thin gas between them.
    out.push_back({"two spheres", field_volume(glm::ivec3(32, 24, 24), [](const glm::dvec3& p) {
                       return std::max(sphere(p, glm::dvec3(10.3, 12.2, 11.9), 5.0),
                                       sphere(p, glm::dvec3(20.7, 12.2, 11.9), 5.0));
                   })});
    out.push_back({"splash 48^3", splash_volume(48)});
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    out.push_back({"random 7^3",
                   field_volume(glm::ivec3(7), [&](const glm::dvec3&) { return uniform(rng); })});
    return out;
}

/// The dual cell (-1..n-1 per axis) that holds p, as an index x fastest.
std::size_t dual_index(const glm::ivec3& cells, const glm::dvec3& p) {
    const glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor(p - 0.5)), glm::ivec3(-1), cells - 1);
    const glm::ivec3 d = cells + 1;
    return std::size_t(c.x + 1) +
           std::size_t(d.x) * (std::size_t(c.y + 1) + std::size_t(d.y) * (c.z + 1));
}

struct Comparison {
    std::size_t port = 0, reference = 0, unmatched = 0, bad_ranges = 0;
    double vertex_error = 0, normal_error = 0;
    std::int64_t port_centres = 0;
    std::size_t reference_centres = 0;
};

/// A port's extraction of a volume at iso 0.5.
using Extract = std::function<gpu::MeshSoup(const Volume<float>&, int refine, NormalMode)>;

Comparison compare(const Extract& extract, const Volume<float>& volume, int refine,
                   NormalMode normals) {
    render::MarchingCubesStats stats;
    const render::TriangleMesh ref = render::marching_cubes(volume, {0.5, refine, normals}, &stats);
    const gpu::MeshSoup soup = extract(volume, refine, normals);
    Comparison out;
    out.port = soup.triangles();
    out.reference = ref.triangles.size();
    out.port_centres = soup.centre_vertices;
    out.reference_centres = stats.centre_vertices;

    // The reference's triangles binned by the dual cell of their centroid.
    const glm::ivec3 cells = volume.cells();
    const std::size_t duals = soup.first.size();
    std::vector<std::vector<std::size_t>> bins(duals);
    const auto ref_vertex = [&](std::size_t t, int i) {
        return glm::dvec3(ref.positions[ref.triangles[t][i]]);
    };
    for (std::size_t t = 0; t < ref.triangles.size(); ++t)
        bins[dual_index(cells, (ref_vertex(t, 0) + ref_vertex(t, 1) + ref_vertex(t, 2)) / 3.0)]
            .push_back(t);
    std::vector<bool> used(ref.triangles.size(), false);

    std::int64_t next_first = 0;
    const glm::ivec3 dual = cells + 1;
    for (std::size_t d = 0; d < duals; ++d) {
        // The non-empty cells' ranges tile the soup in dual-cell order (an empty cell's first
        // is never read).
        if (soup.count[d] > 0) {
            if (soup.first[d] != next_first) ++out.bad_ranges;
            next_first = soup.first[d] + soup.count[d];
        }
        const glm::ivec3 c(int(d % dual.x), int(d / dual.x % dual.y), int(d / (dual.x * dual.y)));
        for (std::int32_t t = soup.first[d]; t < soup.first[d] + soup.count[d]; ++t) {
            const auto port_vertex = [&](int i) {
                return glm::dvec3(soup.positions[std::size_t(3 * t + i)]);
            };
            // The best unused reference triangle binned here or in a neighbour (a centroid on a
            // face may fall on either side), under the 3 rotations that keep the winding.
            double best = 1e30;
            std::size_t best_t = 0;
            int best_rotation = 0;
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const glm::ivec3 n = c + glm::ivec3(dx, dy, dz);
                        if (glm::any(glm::lessThan(n, glm::ivec3(0))) ||
                            glm::any(glm::greaterThanEqual(n, dual)))
                            continue;
                        for (const std::size_t r :
                             bins[std::size_t(n.x) +
                                  std::size_t(dual.x) * (n.y + std::size_t(dual.y) * n.z)]) {
                            if (used[r]) continue;
                            for (int rotation = 0; rotation < 3; ++rotation) {
                                double error = 0;
                                for (int i = 0; i < 3; ++i) {
                                    const glm::dvec3 e = glm::abs(
                                        port_vertex(i) - ref_vertex(r, (i + rotation) % 3));
                                    error = std::max({error, e.x, e.y, e.z});
                                }
                                if (error < best) {
                                    best = error;
                                    best_t = r;
                                    best_rotation = rotation;
                                }
                            }
                        }
                    }
            if (!(best <= vertex_bound)) {
                ++out.unmatched;
                continue;
            }
            used[best_t] = true;
            out.vertex_error = std::max(out.vertex_error, best);
            for (int i = 0; i < 3; ++i) {
                const glm::dvec3 n_port(soup.normals[std::size_t(3 * t + i)]);
                const glm::dvec3 n_ref(ref.normals[ref.triangles[best_t][(i + best_rotation) % 3]]);
                out.normal_error = std::max(out.normal_error, glm::length(n_port - n_ref));
            }
        }
    }
    if (next_first != std::int64_t(out.port)) ++out.bad_ranges;
    return out;
}

/// Prints one comparison and checks it: the same triangle and centre-vertex counts, every port
/// triangle matched, its ranges consistent, vertices and normals within their bounds.
void expect_match(const Comparison& c, const char* backend, const std::string& what) {
    std::printf(
        "%s %s: %7zu triangles (reference %7zu), unmatched %zu, centre vertices %lld (reference "
        "%zu); max vertex error %.2e (bound %.0e), max normal error %.2e (bound %.0e)\n",
        backend, what.c_str(), c.port, c.reference, c.unmatched, (long long)c.port_centres,
        c.reference_centres, c.vertex_error, vertex_bound, c.normal_error, normal_bound);
    EXPECT_GT(c.port, 0u) << what;
    EXPECT_EQ(c.port, c.reference) << what;
    EXPECT_EQ(c.unmatched, 0u) << what;
    EXPECT_EQ(c.bad_ranges, 0u) << what;
    EXPECT_EQ(std::size_t(c.port_centres), c.reference_centres) << what;
    EXPECT_LE(c.vertex_error, vertex_bound) << what;
    EXPECT_LE(c.normal_error, normal_bound) << what;
}

/// Every field, refine and normal mode through `extract` against the reference (`all_modes`
/// false: every field at refine 1 in both normal modes, refine 2 and 4 on the random field
/// with smooth normals, which still takes every code path).
void check_every_field(const Extract& extract, const char* backend, bool all_modes = true) {
    std::size_t centres = 0;
    double worst_vertex = 0, worst_normal = 0;
    for (const Field& field : fields())
        for (const int refine : {1, 2, 4})
            for (const NormalMode normals : {NormalMode::smooth, NormalMode::gradient}) {
                if (!all_modes && refine > 1 &&
                    (!field.name.starts_with("random") || normals != NormalMode::smooth))
                    continue;
                const Comparison c = compare(extract, field.volume, refine, normals);
                const std::string what = field.name + " refine " + std::to_string(refine) + " " +
                                         normal_mode_name(normals);
                expect_match(c, backend, what);
                // Random values make ambiguous faces that loops cross twice; refined sub-cells
                // sample the smoother interpolant and make few (none at refine 2 here).
                if (field.name.starts_with("random") && refine == 1) {
                    EXPECT_GT(c.port_centres, 0) << what << ": the centre path is not exercised";
                }
                centres += std::size_t(c.port_centres);
                worst_vertex = std::max(worst_vertex, c.vertex_error);
                worst_normal = std::max(worst_normal, c.normal_error);
            }
    std::printf(
        "%s, all fields: max vertex error %.2e cells (bound %.0e), max normal error %.2e (bound "
        "%.0e), %zu centre vertices matched\n",
        backend, worst_vertex, vertex_bound, worst_normal, normal_bound, centres);
}

/// The ports' extractions of the 0.5 level, as compare() calls them.
auto opencl_extraction(ClContext& context) {
    return [&context](const Volume<float>& v, int refine, NormalMode normals) {
        return gpu::extract_mesh_soup(context, v.cells(), v.values(), 0.5, refine, normals);
    };
}

auto gl_extraction(GlContext& context) {
    return [&context](const Volume<float>& v, int refine, NormalMode normals) {
        return gpu::extract_gl_mesh_soup(context, v.cells(), v.values(), 0.5, refine, normals);
    };
}

TEST(ClMeshCrossval, MatchesTheReferenceTriangleForTriangle) {
    ClContext context("");
    check_every_field(opencl_extraction(context), "OpenCL");
}

// The GL port's HistoPyramid (gpu/gl/gl_mesh.h, shaders/mesh/), the same checks and bounds, on
// 10 of the 24 combinations: each combination is its own set of defines, which llvmpipe compiles
// and JIT-compiles once (about 1.3 s a program with a cold shader cache: all 24 took 99 s in a
// clean-clone CI, 16 took 66 s here).
TEST(GlMeshCrossval, MatchesTheReferenceTriangleForTriangle) {
    GlContext context("");
    check_every_field(gl_extraction(context), "GL", false);
}

// Issue 11's "on every golden volume": the stored volumes of the golden frames, at refine 1 with
// the golden frames' normals, through both ports.
class MeshOnGoldenVolumes : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(MeshOnGoldenVolumes, BothPortsMatchTheReferenceTriangleForTriangle) {
    const test::GoldenStep g = test::golden_step(GetParam().first, GetParam().second);
    ASSERT_EQ(g.settings.tracer.iso, 0.5) << "compare() extracts the 0.5 level";
    const NormalMode normals = g.settings.tracer.normals;
    const std::string what = test::golden_dir(GetParam().first).filename().string() + " step " +
                             std::to_string(GetParam().second) + " refine 1 " +
                             normal_mode_name(normals);
    ClContext cl("");
    expect_match(compare(opencl_extraction(cl), g.volume, 1, normals), "OpenCL", what);
    GlContext gl("");
    expect_match(compare(gl_extraction(gl), g.volume, 1, normals), "GL", what);
}

INSTANTIATE_TEST_SUITE_P(Golden, MeshOnGoldenVolumes, test::golden_trace_steps(),
                         test::golden_step_name);

}  // namespace
}  // namespace lbmtrace
