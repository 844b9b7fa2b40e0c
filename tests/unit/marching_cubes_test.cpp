// Marching cubes on the dual grid: closed, manifold, outward meshes whose vertices lie on the
// interpolant's iso level, whose area and volume converge with refinement to those of the exact
// trilinear iso-surface (measured by dense line sampling), the same for any thread count.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <glm/geometric.hpp>

#include "reference/render/marching_cubes.h"
#include "reference/render/normals.h"

namespace lbmtrace::render {
namespace {

template <class T = double>
Volume<T> field_volume(const glm::ivec3& cells, auto&& fill) {
    std::vector<double> values;
    for (int k = 0; k < cells.z; ++k)
        for (int j = 0; j < cells.y; ++j)
            for (int i = 0; i < cells.x; ++i)
                values.push_back(std::clamp(fill(glm::dvec3(i, j, k) + 0.5), 0.0, 1.0));
    return Volume<T>(cells, values);
}

/// fill = clamp(0.5 - (|p - c| - r), 0, 1) at the cell centres.
template <class T = double>
Volume<T> sphere_volume(const glm::ivec3& cells, const glm::dvec3& c, double r) {
    return field_volume<T>(cells,
                           [&](const glm::dvec3& p) { return 0.5 - (glm::length(p - c) - r); });
}

struct Topology {
    bool closed = true;     // every directed edge once, its reverse once
    std::size_t edges = 0;  // undirected
    std::size_t bad = 0;    // edges not shared by exactly two oppositely wound triangles
    std::size_t degenerate = 0;
};

Topology topology(const TriangleMesh& mesh) {
    std::vector<std::uint64_t> directed;
    directed.reserve(mesh.triangles.size() * 3);
    Topology t;
    for (const glm::uvec3& tri : mesh.triangles) {
        if (tri.x == tri.y || tri.y == tri.z || tri.z == tri.x) ++t.degenerate;
        const std::uint32_t v[3] = {tri.x, tri.y, tri.z};
        for (int e = 0; e < 3; ++e) directed.push_back(std::uint64_t(v[e]) << 32 | v[(e + 1) % 3]);
    }
    std::sort(directed.begin(), directed.end());
    for (std::size_t i = 0; i < directed.size(); ++i) {
        const std::uint64_t edge = directed[i];
        const bool repeated = (i > 0 && directed[i - 1] == edge) ||
                              (i + 1 < directed.size() && directed[i + 1] == edge);
        const std::uint64_t reverse = edge << 32 | edge >> 32;
        const auto [lo, hi] = std::equal_range(directed.begin(), directed.end(), reverse);
        const auto back = hi - lo;
        if (repeated || back != 1) ++t.bad;
        if ((edge >> 32) < (edge & 0xffffffffu) || back == 0) ++t.edges;
    }
    t.closed = t.bad == 0 && t.degenerate == 0;
    return t;
}

/// Largest |interpolant - iso| over the vertices.
template <class T>
double iso_error(const Volume<T>& volume, const TriangleMesh& mesh, double iso) {
    double worst = 0;
    for (const glm::vec3& p : mesh.positions)
        worst = std::max(worst, std::abs(double(volume.sample(glm::vec<3, T>(p))) - iso));
    return worst;
}

/// Area and volume of the exact iso-surface {interpolant > iso}, from lines along each axis at
/// spacing h over [lo, hi] in the two other axes: the interpolant is linear between dual-cell
/// faces along such a line, so its inside length and crossings are exact; volume = sum of
/// h^2 * inside length, area = sum over crossings of h^2 |n_axis| (since sum_a n_a^2 = 1 and a
/// line along a meets the surface once per h^2 / |n_a| of area), summed over the 3 axes; the
/// volume is averaged over them.
struct Reference {
    double area = 0, volume = 0;
};

Reference dense_reference(const Volume<double>& volume, double iso, const glm::dvec3& lo,
                          const glm::dvec3& hi, double h) {
    Reference ref;
    const glm::ivec3 n = volume.cells();
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, w = (a + 2) % 3;
        const int mu = int(std::ceil((hi[u] - lo[u]) / h)),
                  mw = int(std::ceil((hi[w] - lo[w]) / h));
        for (int iw = 0; iw < mw; ++iw)
            for (int iu = 0; iu < mu; ++iu) {
                glm::dvec3 p(0);
                p[u] = lo[u] + (iu + 0.5) * h;
                p[w] = lo[w] + (iw + 0.5) * h;
                auto at = [&](int i) {
                    glm::dvec3 q = p;
                    q[a] = i + 0.5;
                    return q;
                };
                double f0 = volume.sample(at(-1));
                for (int i = -1; i < n[a]; ++i) {
                    const double f1 = volume.sample(at(i + 1));
                    const bool in0 = f0 > iso, in1 = f1 > iso;
                    if (in0 && in1) ref.volume += h * h;
                    if (in0 != in1) {
                        const double t = (iso - f0) / (f1 - f0);
                        ref.volume += h * h * (in0 ? t : 1 - t);
                        glm::dvec3 q = at(i);
                        q[a] += t;
                        glm::ivec3 cell = Volume<double>::dual_cell_at(q);
                        cell[a] = i;
                        const glm::dvec3 g = trilinear_gradient(
                            volume.corners(cell), q - Volume<double>::dual_cell_origin(cell));
                        ref.area += h * h * std::abs(g[a]) / glm::length(g);
                    }
                    f0 = f1;
                }
            }
    }
    ref.volume /= 3;
    return ref;
}

bool same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
    return a.positions == b.positions && a.normals == b.normals && a.triangles == b.triangles;
}

TEST(MarchingCubes, SphereClosedOnIsoAndConverging) {
    const glm::ivec3 cells(32);
    const glm::dvec3 c(16.3, 15.8, 16.1);
    const double r = 8, iso = 0.5;
    const Volume<double> volume = sphere_volume(cells, c, r);
    const Reference ref = dense_reference(volume, iso, c - (r + 2), c + (r + 2), 1.0 / 16);
    const Reference coarse = dense_reference(volume, iso, c - (r + 2), c + (r + 2), 1.0 / 8);
    std::printf(
        "sphere r = 8: dense-line reference area %.4f volume %.4f (h = 1/8 differs by "
        "%.1e, %.1e); analytic sphere %.4f, %.4f\n",
        ref.area, ref.volume, std::abs(coarse.area - ref.area) / ref.area,
        std::abs(coarse.volume - ref.volume) / ref.volume, 4 * std::numbers::pi * r * r,
        4.0 / 3 * std::numbers::pi * r * r * r);
    double previous_area = 1, previous_volume = 1;
    for (int refine : {1, 2, 4}) {
        MarchingCubesStats stats;
        const TriangleMesh mesh = marching_cubes(volume, {iso, refine, NormalMode::smooth}, &stats);
        const Topology topo = topology(mesh);
        const double area = mesh_area(mesh), vol = mesh_volume(mesh);
        const double area_error = std::abs(area - ref.area) / ref.area;
        const double volume_error = std::abs(vol - ref.volume) / ref.volume;
        const double on_iso = iso_error(volume, mesh, iso);
        // Outward normals: the vertex normals agree with the triangles' winding.
        double agree = 0;
        for (const glm::uvec3& t : mesh.triangles) {
            const glm::vec3 g = glm::cross(mesh.positions[t.y] - mesh.positions[t.x],
                                           mesh.positions[t.z] - mesh.positions[t.x]);
            agree += glm::dot(g, mesh.normals[t.x] + mesh.normals[t.y] + mesh.normals[t.z]) > 0;
        }
        agree /= double(mesh.triangles.size());
        std::printf(
            "refine %d: %zu triangles %zu vertices, bad edges %zu, centre vertices %zu; "
            "area %.4f (rel error %.2e) volume %.4f (rel error %.2e); max |f - iso| at "
            "vertices %.2e (bound 1e-6); normals agree with winding on %.4f; %.2f ms\n",
            refine, mesh.triangles.size(), mesh.positions.size(), topo.bad, stats.centre_vertices,
            area, area_error, vol, volume_error, on_iso, agree, stats.extract_seconds * 1e3);
        EXPECT_TRUE(topo.closed) << topo.bad << " bad edges, " << topo.degenerate << " degenerate";
        EXPECT_EQ(mesh.positions.size() + mesh.triangles.size() - topo.edges, 2u)  // sphere: chi 2
            << "Euler characteristic";
        EXPECT_GT(vol, 0);
        EXPECT_EQ(stats.centre_vertices, 0u);
        // Exact along edges; float positions (|p| < 32, half an ulp 2^-19 per component) and
        // |grad f| <= 1 bound the level error by sqrt(3) 2^-19 < 1e-6 (plus rounding of t).
        EXPECT_LT(on_iso, 1e-6);
        EXPECT_GT(agree, 0.999);
        EXPECT_LT(area_error, refine == 1 ? 2e-2 : previous_area);
        EXPECT_LT(volume_error, refine == 1 ? 2e-2 : previous_volume);
        previous_area = area_error;
        previous_volume = volume_error;
    }
    EXPECT_LT(previous_area, 2e-3);
    EXPECT_LT(previous_volume, 2e-3);
}

TEST(MarchingCubes, FloatVolumeMatchesDouble) {
    const glm::ivec3 cells(24);
    const glm::dvec3 c(12.2, 11.7, 12.4);
    const Volume<double> vd = sphere_volume<double>(cells, c, 7);
    const Volume<float> vf = sphere_volume<float>(cells, c, 7);
    for (int refine : {1, 4}) {
        const TriangleMesh md = marching_cubes(vd, {0.5, refine}),
                           mf = marching_cubes(vf, {0.5, refine});
        EXPECT_TRUE(topology(mf).closed);
        double worst = 0;
        ASSERT_EQ(md.positions.size(), mf.positions.size());
        for (std::size_t i = 0; i < md.positions.size(); ++i)
            worst = std::max(worst, double(glm::length(md.positions[i] - mf.positions[i])));
        std::printf("refine %d: float versus double vertex distance %.2e (bound 1e-4)\n", refine,
                    worst);
        EXPECT_LT(worst, 1e-4);
    }
}

TEST(MarchingCubes, OneCellDroplet) {
    Volume<double> volume(glm::ivec3(5));
    volume.set({2, 2, 2}, 1.0);
    const Reference ref = dense_reference(volume, 0.5, glm::dvec3(1.5), glm::dvec3(3.5), 1.0 / 64);
    for (int refine : {1, 2, 4}) {
        const TriangleMesh mesh = marching_cubes(volume, {0.5, refine});
        const Topology topo = topology(mesh);
        const double vol = mesh_volume(mesh), area = mesh_area(mesh);
        std::printf(
            "droplet refine %d: %zu triangles %zu vertices, closed %d, volume %.5f (dense "
            "%.5f), area %.5f (dense %.5f), max |f - iso| %.1e\n",
            refine, mesh.triangles.size(), mesh.positions.size(), topo.closed, vol, ref.volume,
            area, ref.area, iso_error(volume, mesh, 0.5));
        EXPECT_TRUE(topo.closed);
        EXPECT_EQ(mesh.positions.size() + mesh.triangles.size() - topo.edges, 2u);
        EXPECT_GT(vol, 0);
        EXPECT_LT(iso_error(volume, mesh, 0.5), 1e-6);
        if (refine == 1) {
            EXPECT_EQ(mesh.triangles.size(), 8u);  // an octahedron: one corner in 8 dual cells
            EXPECT_EQ(mesh.positions.size(), 6u);
        }
        if (refine == 4) {
            // Vertices at quarter-cell spacing on a body about 1.2 cells wide.
            EXPECT_LT(std::abs(vol - ref.volume) / ref.volume, 0.08);
        }
    }
}

TEST(MarchingCubes, BodiesTouchingTheBoundaryAreClosed) {
    const glm::ivec3 cells(20, 16, 12);
    // A pool filling the lower half (touching 5 faces), a sphere cut by a corner of the domain
    // and the full domain.
    const std::vector<std::pair<const char*, Volume<double>>> cases = {
        {"pool", field_volume(cells, [](const glm::dvec3& p) { return 6.3 - p.y; })},
        {"corner sphere", sphere_volume(cells, glm::dvec3(1, 2, 1), 6)},
        {"full", field_volume(cells, [](const glm::dvec3&) { return 1.0; })},
    };
    for (const auto& [name, volume] : cases)
        for (int refine : {1, 2, 4}) {
            const TriangleMesh mesh = marching_cubes(volume, {0.5, refine});
            const Topology topo = topology(mesh);
            const Reference ref =
                dense_reference(volume, 0.5, glm::dvec3(-0.5), glm::dvec3(cells) + 0.5, 1.0 / 8);
            const double vol = mesh_volume(mesh);
            std::printf("%s refine %d: %zu triangles, closed %d, volume %.3f (dense %.3f)\n", name,
                        refine, mesh.triangles.size(), topo.closed, vol, ref.volume);
            EXPECT_FALSE(mesh.empty());
            EXPECT_TRUE(topo.closed) << name << " " << topo.bad << " bad edges";
            EXPECT_LT(std::abs(vol - ref.volume) / ref.volume, 0.02) << name;
        }
}

TEST(MarchingCubes, EveryCornerConfigurationIsClosed) {
    // All 256 inside/outside patterns of one dual cell's corners, with random values on each
    // side, so ambiguous faces are decided both ways.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> high(0.51, 1.0), low(0.0, 0.49);
    std::size_t meshes = 0, centres = 0;
    double worst = 0;
    for (int trial = 0; trial < 8; ++trial)
        for (int config = 0; config < 256; ++config) {
            Volume<double> volume(glm::ivec3(2));
            for (int n = 0; n < 8; ++n)
                volume.set({n & 1, (n >> 1) & 1, n >> 2}, (config >> n) & 1 ? high(rng) : low(rng));
            MarchingCubesStats stats;
            const TriangleMesh mesh = marching_cubes(volume, {0.5, 1 + trial % 2}, &stats);
            const Topology topo = topology(mesh);
            EXPECT_TRUE(topo.closed) << "config " << config << " trial " << trial;
            if (config != 0) {
                EXPECT_GT(mesh_volume(mesh), 0) << "config " << config;
            }
            centres += stats.centre_vertices;
            worst = std::max(worst, iso_error(volume, mesh, 0.5));
            ++meshes;
        }
    std::printf(
        "%zu corner configurations: all closed; loop-centre vertices %zu (max |f - iso| "
        "%.1e)\n",
        meshes, centres, worst);
    EXPECT_LT(worst, 1e-6);
}

TEST(MarchingCubes, SameMeshForAnyThreadCount) {
    const Volume<float> volume =
        field_volume<float>(glm::ivec3(40, 36, 44), [](const glm::dvec3& p) {
            return std::max(0.5 - (glm::length(p - glm::dvec3(20, 24, 21)) - 7), 9.2 - p.y) +
                   0.3 * std::sin(p.x * 0.7) * std::cos(p.z * 0.5);
        });
    // Gradient normals depend on the cell that made a vertex; a vertex shared by two slabs must
    // keep the lower slab's normal however the slabs were scheduled (once it did not: the two
    // slabs both wrote it). Several 2-thread runs, so that a race would show.
    for (const NormalMode normals : {NormalMode::smooth, NormalMode::gradient}) {
        for (int refine : {1, 2}) {
            const MarchingCubesSettings settings{0.5, refine, normals};
            TriangleMesh one;
            tbb::task_arena(1).execute([&] { one = marching_cubes(volume, settings); });
            int identical = 0;
            constexpr int runs = 4;
            for (int run = 0; run < runs; ++run) {
                TriangleMesh two;
                tbb::task_arena(2).execute([&] { two = marching_cubes(volume, settings); });
                identical += same_mesh(one, two);
            }
            std::printf(
                "%s normals, refine %d: %zu triangles, %d of %d 2-thread meshes identical "
                "to the 1-thread mesh\n",
                normal_mode_name(normals), refine, one.triangles.size(), identical, runs);
            EXPECT_EQ(identical, runs);
            EXPECT_TRUE(topology(one).closed);
        }
    }
}

TEST(MarchingCubes, EmptyAndInvalid) {
    const Volume<double> zeros(glm::ivec3(8));
    EXPECT_TRUE(marching_cubes(zeros).empty());
    EXPECT_TRUE(marching_cubes(zeros).positions.empty());
    EXPECT_TRUE(marching_cubes(Volume<double>()).empty());
    EXPECT_DOUBLE_EQ(mesh_area(TriangleMesh{}), 0);
    EXPECT_DOUBLE_EQ(mesh_volume(TriangleMesh{}), 0);
    EXPECT_THROW(marching_cubes(zeros, {0.5, 3}), std::invalid_argument);
    EXPECT_THROW(marching_cubes(zeros, {std::nan(""), 1}), std::invalid_argument);
}

TEST(MarchingCubes, SplashFieldIsClosedAtEveryRefinement) {
    // A splash-like field (pool, drop, a few droplets) at 64^3: every refinement gives a closed
    // surface. (Extraction times: `lbmtrace bench render --backend opencl`.)
    const Volume<float> volume = field_volume<float>(glm::ivec3(64), [&](const glm::dvec3& p) {
        double f = 0.5 - (p.y - 18);
        f = std::max(f, 0.5 - (glm::length(p - glm::dvec3(32, 40, 30)) - 9));
        for (int d = 0; d < 6; ++d)
            f = std::max(
                f, 0.5 - (glm::length(p - glm::dvec3(12 + 8 * d, 28 + d, 44)) - (0.6 + 0.3 * d)));
        return f;
    });
    for (int refine : {1, 2, 4}) {
        MarchingCubesStats stats;
        const TriangleMesh mesh = marching_cubes(volume, {0.5, refine}, &stats);
        std::printf(
            "64^3 refine %d: %zu triangles %zu vertices, %zu active dual cells, %zu centre "
            "vertices\n",
            refine, mesh.triangles.size(), mesh.positions.size(), stats.active_dual_cells,
            stats.centre_vertices);
        EXPECT_GT(mesh.triangles.size(), 0u) << "refine " << refine;
        EXPECT_TRUE(topology(mesh).closed) << "refine " << refine;
    }
}

}  // namespace
}  // namespace lbmtrace::render
