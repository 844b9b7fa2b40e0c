#include "reference/render/marching_cubes.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "reference/render/normals.h"

namespace lbmtrace::render {
namespace {

// Cube corner n sits at (n & 1, (n >> 1) & 1, n >> 2). Edge e (0..11) runs along axis e / 4 from
// corner kEdgeLower[e] (whose bit for that axis is 0) to the corner with that bit set.
constexpr std::array<int, 12> kEdgeLower = {0, 2, 4, 6, 0, 1, 4, 5, 0, 1, 2, 3};

constexpr int edge_axis(int e) {
    return e / 4;
}
constexpr int edge_upper(int e) {
    return kEdgeLower[e] | (1 << edge_axis(e));
}

// The edge joining two corners that differ in one bit.
constexpr int edge_between(int a, int b) {
    const int lower = a < b ? a : b;
    const int axis = (a ^ b) == 1 ? 0 : (a ^ b) == 2 ? 1 : 2;
    for (int e = axis * 4; e < axis * 4 + 4; ++e)
        if (kEdgeLower[e] == lower) return e;
    return -1;
}

// The six faces, corners counter-clockwise seen from outside the cube (right-handed about the
// outward normal): -x, +x, -y, +y, -z, +z.
constexpr std::array<std::array<int, 4>, 6> kFaces = {
    {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}}};

struct Tables {
    std::array<std::array<int, 4>, 6> face_edges{};  // face edge k joins face corners k and k+1
    std::array<std::array<bool, 12>, 12> share_face{};
};

constexpr Tables make_tables() {
    Tables t{};
    for (int f = 0; f < 6; ++f)
        for (int k = 0; k < 4; ++k)
            t.face_edges[f][k] = edge_between(kFaces[f][k], kFaces[f][(k + 1) % 4]);
    for (int f = 0; f < 6; ++f)
        for (int a : t.face_edges[f])
            for (int b : t.face_edges[f]) t.share_face[a][b] = true;
    return t;
}
constexpr Tables kTables = make_tables();

// a + t (b - a) with the ends exact: t = 0 gives a and t = 1 gives b bit for bit, so a point on a
// face shared by two dual cells gets the same value from both.
template <class T>
T lerp_exact(T a, T b, T t) {
    return t == T(1) ? b : a + t * (b - a);
}

template <class T>
T trilinear_exact(const std::array<T, 8>& c, T x, T y, T z) {
    const T c00 = lerp_exact(c[0], c[1], x), c10 = lerp_exact(c[2], c[3], x);
    const T c01 = lerp_exact(c[4], c[5], x), c11 = lerp_exact(c[6], c[7], x);
    return lerp_exact(lerp_exact(c00, c10, y), lerp_exact(c01, c11, y), z);
}

// Dual z-layers per slab: fixed, so the partition (and the merge order) never depends on threads.
constexpr int kSlabLayers = 4;

template <class T>
struct Slab {
    std::vector<std::int64_t> edge_ids;  // -1 for a loop-centre vertex (never shared)
    std::vector<glm::vec<3, T>> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::uvec3> triangles;  // local vertex indices
    std::unordered_map<std::int64_t, std::uint32_t> index_of;
    std::size_t active = 0, cubes = 0, centres = 0;
};

template <class T>
class SlabExtractor {
  public:
    using Vec3 = glm::vec<3, T>;

    SlabExtractor(const Volume<T>& volume, const MarchingCubesSettings& settings, Slab<T>& out)
        : volume_(volume),
          settings_(settings),
          out_(out),
          r_(settings.refine),
          iso_(T(settings.iso)) {
        const glm::ivec3 n = volume.cells();
        points_ = glm::i64vec3(n + 1) * std::int64_t(r_) + std::int64_t(1);
        samples_.resize(std::size_t(r_ + 1) * (r_ + 1) * (r_ + 1));
    }

    void dual_cell(const glm::ivec3& cell) {
        const std::array<T, 8> c = volume_.corners(cell);
        const ValueRange<T> range = value_range(c);
        // Inside is value > iso; the interpolant stays in [min, max], so a cell with max <= iso
        // or min > iso has no crossing at any refinement.
        if (!(range.max > iso_ && range.min <= iso_)) return;
        ++out_.active;
        cell_ = cell;
        const int r = r_, m = r + 1;
        const T inv = T(1) / T(r);
        for (int z = 0; z <= r; ++z)
            for (int y = 0; y <= r; ++y)
                for (int x = 0; x <= r; ++x)
                    samples_[std::size_t(x + m * (y + m * z))] =
                        r == 1 ? c[std::size_t(x + 2 * y + 4 * z)]
                               : trilinear_exact(c, T(x) * inv, T(y) * inv, T(z) * inv);
        for (int z = 0; z < r; ++z)
            for (int y = 0; y < r; ++y)
                for (int x = 0; x < r; ++x) {
                    std::array<T, 8> v;
                    for (int k = 0; k < 8; ++k)
                        v[std::size_t(k)] = samples_[std::size_t(
                            (x + (k & 1)) + m * ((y + ((k >> 1) & 1)) + m * (z + (k >> 2))))];
                    cube({x, y, z}, v);
                }
    }

  private:
    // Refined lattice index of sub-cell `sub`'s corner `corner` in dual cell cell_.
    glm::i64vec3 lattice(const glm::ivec3& sub, int corner) const {
        const glm::ivec3 offset(corner & 1, (corner >> 1) & 1, corner >> 2);
        return glm::i64vec3(cell_ + 1) * std::int64_t(r_) + glm::i64vec3(sub + offset);
    }

    Vec3 lattice_position(const glm::i64vec3& g) const {
        return Vec3(T(g.x), T(g.y), T(g.z)) / T(r_) - T(0.5);
    }

    std::uint32_t edge_vertex(const glm::ivec3& sub, const std::array<T, 8>& v, int e) {
        const int lo = kEdgeLower[std::size_t(e)], hi = edge_upper(e), axis = edge_axis(e);
        const glm::i64vec3 g = lattice(sub, lo);
        const std::int64_t id = ((g.z * points_.y + g.y) * points_.x + g.x) * 3 + axis;
        const auto [it, inserted] =
            out_.index_of.try_emplace(id, std::uint32_t(out_.positions.size()));
        if (!inserted) return it->second;
        const T a = v[std::size_t(lo)], b = v[std::size_t(hi)];
        const T t = (iso_ - a) / (b - a);
        Vec3 p = lattice_position(g);
        p[axis] += t / T(r_);
        add_vertex(id, p);
        return it->second;
    }

    std::uint32_t add_vertex(std::int64_t id, const Vec3& p) {
        out_.edge_ids.push_back(id);
        out_.positions.push_back(p);
        out_.normals.push_back(glm::vec3(surface_normal(volume_, cell_, p, settings_.normals)));
        return std::uint32_t(out_.positions.size() - 1);
    }

    void cube(const glm::ivec3& sub, const std::array<T, 8>& v) {
        unsigned inside = 0;
        for (int k = 0; k < 8; ++k)
            if (v[std::size_t(k)] > iso_) inside |= 1u << k;
        if (inside == 0 || inside == 255) return;
        ++out_.cubes;
        // next[e]: the edge whose crossing follows e's along the face segment that starts at e.
        std::array<int, 12> next;
        next.fill(-1);
        for (int f = 0; f < 6; ++f) {
            const auto& corner = kFaces[std::size_t(f)];
            const auto& edge = kTables.face_edges[std::size_t(f)];
            std::array<bool, 4> in;
            for (int k = 0; k < 4; ++k)
                in[std::size_t(k)] = (inside >> corner[std::size_t(k)]) & 1u;
            // Face edge k runs from corner k to corner k+1 (counter-clockwise): an entry where
            // it goes from outside to inside, an exit the other way. Segments run entry -> exit.
            int crossings = 0, entry = -1, exit = -1;
            for (int k = 0; k < 4; ++k) {
                const bool a = in[std::size_t(k)], b = in[std::size_t((k + 1) % 4)];
                if (a == b) continue;
                ++crossings;
                (b ? entry : exit) = k;
            }
            if (crossings == 2) {
                next[std::size_t(edge[std::size_t(entry)])] = edge[std::size_t(exit)];
            } else if (crossings == 4) {
                // Ambiguous: inside corners diagonal. The asymptotic decider, on the face's
                // corners in ascending index order (the same order for both cells sharing it).
                std::array<int, 4> sorted = corner;
                std::sort(sorted.begin(), sorted.end());
                const T a00 = v[std::size_t(sorted[0])], a10 = v[std::size_t(sorted[1])];
                const T a01 = v[std::size_t(sorted[2])], a11 = v[std::size_t(sorted[3])];
                const T saddle = (a00 * a11 - a10 * a01) / (a00 + a11 - a10 - a01);
                const bool joined = saddle > iso_;  // the inside corners connect through the centre
                for (int k = 0; k < 4; ++k) {
                    if (in[std::size_t(k)] || !in[std::size_t((k + 1) % 4)]) continue;  // not entry
                    // Joined: cut off the outside corner k (previous exit); else the inside
                    // corner k+1 (next exit).
                    const int to = joined ? (k + 3) % 4 : (k + 1) % 4;
                    next[std::size_t(edge[std::size_t(k)])] = edge[std::size_t(to)];
                }
            }
        }
        std::array<bool, 12> done{};
        std::array<int, 12> loop;
        std::array<std::uint32_t, 12> ids;
        for (int start = 0; start < 12; ++start) {
            if (next[std::size_t(start)] < 0 || done[std::size_t(start)]) continue;
            int m = 0;
            for (int e = start; !done[std::size_t(e)]; e = next[std::size_t(e)]) {
                done[std::size_t(e)] = true;
                loop[std::size_t(m)] = e;
                ids[std::size_t(m)] = edge_vertex(sub, v, e);
                ++m;
            }
            polygon(sub, v, loop, ids, m);
        }
    }

    // Triangulates a loop as a fan from a vertex none of whose diagonals joins two vertices on a
    // common cube face: such a diagonal could be made by the neighbour across that face too, and
    // that edge would then have four triangles. That happens only for a loop that crosses an
    // ambiguous face twice; there the fan goes around an extra vertex, the loop's mean moved onto
    // the iso-surface by Newton steps on the cell's trilinear interpolant (counted in the stats).
    void polygon(const glm::ivec3& sub, const std::array<T, 8>& v, const std::array<int, 12>& loop,
                 const std::array<std::uint32_t, 12>& ids, int m) {
        int apex = -1;
        for (int s = 0; s < m && apex < 0; ++s) {
            bool ok = true;
            for (int i = 2; i + 1 < m && ok; ++i)
                ok = !kTables.share_face[std::size_t(loop[std::size_t(s)])]
                                        [std::size_t(loop[std::size_t((s + i) % m)])];
            if (ok) apex = s;
        }
        // The loop runs entry -> exit on each face, counter-clockwise seen from outside.
        auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
            out_.triangles.push_back({a, b, c});
        };
        if (apex >= 0) {
            for (int i = 1; i + 1 < m; ++i)
                emit(ids[std::size_t(apex)], ids[std::size_t((apex + i) % m)],
                     ids[std::size_t((apex + i + 1) % m)]);
            return;
        }
        const Vec3 origin = lattice_position(lattice(sub, 0));
        Vec3 q(0);
        for (int i = 0; i < m; ++i) q += out_.positions[ids[std::size_t(i)]];
        q = (q / T(m) - origin) * T(r_);  // local coordinates in the (refined) cell
        for (int step = 0; step < 16; ++step) {
            const T f = trilinear(v, q) - iso_;
            const Vec3 g = trilinear_gradient(v, q);
            const T g2 = glm::dot(g, g);
            if (f == T(0) || !(g2 > T(0))) break;
            q = glm::clamp(q - g * (f / g2), Vec3(0), Vec3(1));
        }
        const std::uint32_t c = add_vertex(-1, origin + q / T(r_));
        ++out_.centres;
        for (int i = 0; i < m; ++i) emit(c, ids[std::size_t(i)], ids[std::size_t((i + 1) % m)]);
    }

    const Volume<T>& volume_;
    const MarchingCubesSettings& settings_;
    Slab<T>& out_;
    int r_;
    T iso_;
    glm::i64vec3 points_;
    glm::ivec3 cell_{0};
    std::vector<T> samples_;
};

}  // namespace

template <class T>
TriangleMesh marching_cubes(const Volume<T>& volume, const MarchingCubesSettings& settings,
                            MarchingCubesStats* stats) {
    const auto start = std::chrono::steady_clock::now();
    if (settings.refine != 1 && settings.refine != 2 && settings.refine != 4)
        throw std::invalid_argument("marching_cubes: refine must be 1, 2 or 4, not " +
                                    std::to_string(settings.refine));
    if (!std::isfinite(settings.iso))
        throw std::invalid_argument("marching_cubes: the iso value must be finite");

    const DualGrid grid = volume.dual_grid();
    TriangleMesh mesh;
    std::vector<Slab<T>> slabs;
    if (!grid.empty()) {
        const int layers = grid.upper.z - grid.lower.z;
        slabs.resize(std::size_t((layers + kSlabLayers - 1) / kSlabLayers));
        tbb::parallel_for(std::size_t(0), slabs.size(), [&](std::size_t s) {
            SlabExtractor<T> extractor(volume, settings, slabs[s]);
            const int z0 = grid.lower.z + int(s) * kSlabLayers;
            const int z1 = std::min(z0 + kSlabLayers, grid.upper.z);
            for (int k = z0; k < z1; ++k)
                for (int j = grid.lower.y; j < grid.upper.y; ++j)
                    for (int i = grid.lower.x; i < grid.upper.x; ++i)
                        extractor.dual_cell({i, j, k});
        });
    }

    // Merge in slab order. Only a vertex on an x or y edge of a slab's bottom lattice plane can
    // already exist (in the slab below); every other vertex is new.
    const std::int64_t r = settings.refine;
    const glm::i64vec3 points = glm::i64vec3(volume.cells() + 1) * r + std::int64_t(1);
    std::vector<std::vector<std::uint32_t>> remap(slabs.size());
    std::vector<std::uint32_t> first_new(slabs.size());
    std::vector<std::size_t> first_vertex(slabs.size());
    std::size_t vertices = 0, triangles = 0;
    for (std::size_t s = 0; s < slabs.size(); ++s) {
        first_vertex[s] = vertices;
        const Slab<T>& slab = slabs[s];
        const std::int64_t bottom = (std::int64_t(s) * kSlabLayers) * r;  // lattice z of the plane
        auto& map = remap[s];
        map.resize(slab.positions.size());
        for (std::size_t v = 0; v < slab.positions.size(); ++v) {
            const std::int64_t id = slab.edge_ids[v];
            if (s > 0 && id >= 0 && id % 3 != 2 && (id / 3) / (points.x * points.y) == bottom) {
                const auto found = slabs[s - 1].index_of.find(id);
                if (found != slabs[s - 1].index_of.end()) {
                    map[v] = remap[s - 1][found->second];
                    continue;
                }
            }
            if (vertices >= std::numeric_limits<std::uint32_t>::max())
                throw std::invalid_argument("marching_cubes: too many vertices for 32-bit indices");
            map[v] = std::uint32_t(vertices++);
        }
        first_new[s] = std::uint32_t(triangles);
        triangles += slab.triangles.size();
    }
    mesh.positions.resize(vertices);
    mesh.normals.resize(vertices);
    mesh.triangles.resize(triangles);
    tbb::parallel_for(std::size_t(0), slabs.size(), [&](std::size_t s) {
        const Slab<T>& slab = slabs[s];
        const auto& map = remap[s];
        // A vertex shared with the slab below is that slab's to write: its normal (gradient
        // mode) came from the cell that made it there, and two writers would race.
        for (std::size_t v = 0; v < slab.positions.size(); ++v) {
            if (map[v] < first_vertex[s]) continue;
            mesh.positions[map[v]] = glm::vec3(slab.positions[v]);
            mesh.normals[map[v]] = slab.normals[v];
        }
        for (std::size_t t = 0; t < slab.triangles.size(); ++t) {
            const glm::uvec3 tri = slab.triangles[t];
            mesh.triangles[first_new[s] + t] = {map[tri.x], map[tri.y], map[tri.z]};
        }
    });

    if (stats) {
        *stats = {};
        for (const Slab<T>& slab : slabs) {
            stats->active_dual_cells += slab.active;
            stats->cubes += slab.cubes;
            stats->centre_vertices += slab.centres;
        }
        stats->extract_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return mesh;
}

template TriangleMesh marching_cubes(const Volume<float>&, const MarchingCubesSettings&,
                                     MarchingCubesStats*);
template TriangleMesh marching_cubes(const Volume<double>&, const MarchingCubesSettings&,
                                     MarchingCubesStats*);

double mesh_area(const TriangleMesh& mesh) {
    double area = 0;
    for (const glm::uvec3& t : mesh.triangles) {
        const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
        area += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    return area;
}

double mesh_volume(const TriangleMesh& mesh) {
    if (mesh.positions.empty()) return 0;
    // About the first vertex, which keeps the terms small (a closed mesh's volume does not
    // depend on the origin).
    const glm::dvec3 o(mesh.positions[0]);
    double volume = 0;
    for (const glm::uvec3& t : mesh.triangles) {
        const glm::dvec3 a = glm::dvec3(mesh.positions[t.x]) - o,
                         b = glm::dvec3(mesh.positions[t.y]) - o,
                         c = glm::dvec3(mesh.positions[t.z]) - o;
        volume += glm::dot(a, glm::cross(b, c));
    }
    return volume / 6.0;
}

}  // namespace lbmtrace::render
