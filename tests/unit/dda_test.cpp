// The DDA against a brute-force walk, its special rays, a long ray, and the two-level walk over
// the MinMaxGrid against the plain one.
//
// The brute force marches the ray (clipped by its own slab test) with samples at the midpoints
// of steps of 1e-4 cells, takes the dual cell floor(p - 0.5) of each sample (clamped into the
// grid, for rays in the grid's upper face plane) and lists the distinct cells in order. The
// comparison rule:
// - random rays are redrawn when two plane crossings, or a crossing and an end of the clipped
//   segment, lie closer than 4 steps: the brute force cannot resolve such short cells;
// - a ray through an edge or a corner (tied crossings) steps across it at once in the DDA, and no
//   brute-force sample lands exactly on the edge, so neither lists the cells touched over zero
//   length there; DDA cells shorter than rounding (1e-9 cells; 1e-5 in float) would be dropped;
// - a ray lying in a face plane (a zero component, +0 or -0) walks the cells on the + side of it,
//   as floor() does in the brute force;
// - an origin on a face, edge or corner starts in the cell the ray heads into; the brute force's
//   first sample, half a step along, is in that cell.
// Then the cell lists must be equal and every sample of a cell must lie in the DDA's
// [t_in, t_out] for it (to rounding).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "reference/render/dda.h"
#include "reference/render/min_max_grid.h"
#include "reference/render/volume.h"

namespace lbmtrace::render {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
constexpr double step_cells = 1e-4;  // brute-force step

struct Timer {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
};

template <class T>
std::vector<DualCellCrossing<T>> dda_cells(const DualGrid& grid, const DdaRay<T>& ray) {
    std::vector<DualCellCrossing<T>> cells;
    walk_dual_cells(grid, ray, [&](const DualCellCrossing<T>& c) {
        cells.push_back(c);
        return WalkControl::proceed;
    });
    return cells;
}

/// The test's own slab clip, in double: [t0, t1] or t0 >= t1 for none.
std::pair<double, double> slab_clip(const DualGrid& grid, const DdaRay<double>& ray) {
    double t0 = ray.t_min, t1 = ray.t_max;
    for (int a = 0; a < 3; ++a) {
        const double lo = grid.lower[a] + 0.5, hi = grid.upper[a] + 0.5;
        const double o = ray.origin[a], d = ray.direction[a];
        if (d == 0.0) {
            if (o < lo || o > hi) return {1.0, 0.0};
            continue;
        }
        const double ta = (lo - o) / d, tb = (hi - o) / d;
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    return {t0, t1};
}

struct BruteCell {
    glm::ivec3 cell;
    double t_first;  // first and last sample in the cell
    double t_last;
};

std::vector<BruteCell> brute_force_cells(const DualGrid& grid, const DdaRay<double>& ray) {
    std::vector<BruteCell> cells;
    const auto [t0, t1] = slab_clip(grid, ray);
    if (!(t0 < t1)) return cells;
    const double h = step_cells / glm::length(ray.direction);
    for (std::int64_t k = 0;; ++k) {
        const double t = t0 + (double(k) + 0.5) * h;
        if (t >= t1) break;
        const glm::dvec3 p = ray.origin + t * ray.direction;
        const glm::ivec3 cell =
            glm::clamp(glm::ivec3(glm::floor(p - 0.5)), grid.lower, grid.upper - 1);
        if (cells.empty() || cells.back().cell != cell)
            cells.push_back({cell, t, t});
        else
            cells.back().t_last = t;
    }
    return cells;
}

/// The smallest gap between consecutive plane crossings in the clipped segment, its ends
/// included (planes through the segment's start do not count: the walk starts past them).
double smallest_crossing_gap(const DualGrid& grid, const DdaRay<double>& ray) {
    const auto [t0, t1] = slab_clip(grid, ray);
    if (!(t0 < t1)) return infinity;
    std::vector<double> ts{t0, t1};
    for (int a = 0; a < 3; ++a) {
        if (ray.direction[a] == 0.0) continue;
        for (int plane = grid.lower[a]; plane <= grid.upper[a]; ++plane) {
            const double t = (plane + 0.5 - ray.origin[a]) / ray.direction[a];
            if (t > t0 && t < t1) ts.push_back(t);
        }
    }
    std::sort(ts.begin(), ts.end());
    double gap = infinity;
    for (std::size_t n = 1; n < ts.size(); ++n) gap = std::min(gap, ts[n] - ts[n - 1]);
    return gap;
}

std::string describe(const DdaRay<double>& ray) {
    std::ostringstream s;
    s.precision(17);
    s << "ray o=(" << ray.origin.x << ", " << ray.origin.y << ", " << ray.origin.z << ") d=("
      << ray.direction.x << ", " << ray.direction.y << ", " << ray.direction.z << ") t=["
      << ray.t_min << ", " << ray.t_max << "]";
    return s.str();
}

/// Compares the DDA (in T) with the brute force on the ray (given in double, exactly
/// representable in T). Returns "" on agreement, else what differs.
template <class T>
std::string compare_with_brute_force(const DualGrid& grid, const DdaRay<double>& ray,
                                     std::int64_t* cells_compared = nullptr) {
    const DdaRay<T> ray_t{glm::vec<3, T>(ray.origin), glm::vec<3, T>(ray.direction), T(ray.t_min),
                          T(ray.t_max)};
    const std::vector<DualCellCrossing<T>> all = dda_cells(grid, ray_t);
    const std::vector<BruteCell> brute = brute_force_cells(grid, ray);
    const double rounding = sizeof(T) == 8 ? 1e-9 : 1e-5;
    std::vector<DualCellCrossing<T>> dda;
    for (std::size_t n = 0; n < all.size(); ++n) {
        if (!(all[n].t_in < all[n].t_out)) return "empty or inverted t range in the DDA";
        if (n > 0 && all[n].t_in != all[n - 1].t_out) return "DDA t ranges not contiguous";
        if (!grid.contains(all[n].dual_cell)) return "DDA cell outside the grid";
        // Lengths in cells; rounding grows with the distance along the ray.
        const double speed = glm::length(ray.direction);
        if (double(all[n].t_out - all[n].t_in) * speed >
            rounding * (1.0 + std::abs(double(all[n].t_in)) * speed))
            dda.push_back(all[n]);
    }
    std::ostringstream s;
    if (dda.size() != brute.size())
        s << "DDA " << dda.size() << " cells, brute force " << brute.size();
    for (std::size_t n = 0; n < std::min(dda.size(), brute.size()) && s.str().empty(); ++n) {
        const double speed = glm::length(ray.direction);
        const double tol = rounding * (1.0 + std::abs(brute[n].t_last) * speed) / speed;
        if (dda[n].dual_cell != brute[n].cell)
            s << "cell " << n << ": DDA (" << dda[n].dual_cell.x << "," << dda[n].dual_cell.y << ","
              << dda[n].dual_cell.z << "), brute force (" << brute[n].cell.x << ","
              << brute[n].cell.y << "," << brute[n].cell.z << ")";
        else if (brute[n].t_first < double(dda[n].t_in) - tol ||
                 brute[n].t_last > double(dda[n].t_out) + tol)
            s << "cell " << n << ": samples over [" << brute[n].t_first << ", " << brute[n].t_last
              << "] outside the DDA's [" << dda[n].t_in << ", " << dda[n].t_out << "]";
    }
    if (cells_compared) *cells_compared += std::int64_t(brute.size());
    return s.str().empty() ? "" : describe(ray) + ": " + s.str();
}

const DualGrid test_grid = Volume<double>(glm::ivec3(9, 7, 6)).dual_grid();

/// A random ray: origin inside the grid's box or up to 6 cells outside it, random direction of
/// random length, t range from 0 or later, to infinity or a random end.
DdaRay<double> random_ray(std::mt19937_64& rng, const DualGrid& grid) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> gauss;
    const glm::dvec3 lo = grid.box_min<double>(), hi = grid.box_max<double>();
    const auto point_in = [&](const glm::dvec3& a, const glm::dvec3& b) {
        return a + (b - a) * glm::dvec3(unit(rng), unit(rng), unit(rng));
    };
    DdaRay<double> ray;
    const bool outside = unit(rng) < 0.5;
    if (!outside) {
        ray.origin = point_in(lo, hi);
    } else {
        do ray.origin = point_in(lo - 6.0, hi + 6.0);
        while (glm::all(glm::greaterThanEqual(ray.origin, lo)) &&
               glm::all(glm::lessThanEqual(ray.origin, hi)));
    }
    // Outside origins mostly aim into the box, so that most rays cross it.
    const glm::dvec3 direction =
        outside && unit(rng) < 0.7 ? glm::normalize(point_in(lo, hi) - ray.origin)
                                   : glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng)));
    const double speed = std::pow(10.0, 2.0 * unit(rng) - 1.0);  // |direction| in [0.1, 10]
    ray.direction = speed * direction;
    if (unit(rng) < 0.3) ray.t_min = 8.0 * unit(rng) / speed;
    if (unit(rng) < 0.4) ray.t_max = ray.t_min + 15.0 * unit(rng) / speed;
    return ray;
}

TEST(Dda, RandomRaysVisitTheBruteForceCells) {
    const Timer timer;
    std::mt19937_64 rng(2024);
    const int rays = 10000;
    int redrawn = 0, missed = 0, mismatches = 0;
    std::int64_t cells = 0;
    for (int n = 0; n < rays; ++n) {
        DdaRay<double> ray = random_ray(rng, test_grid);
        while (smallest_crossing_gap(test_grid, ray) * glm::length(ray.direction) <
               4 * step_cells) {
            ray = random_ray(rng, test_grid);
            ++redrawn;
        }
        const std::int64_t before = cells;
        const std::string error = compare_with_brute_force<double>(test_grid, ray, &cells);
        if (cells == before) ++missed;
        if (!error.empty()) {
            if (++mismatches <= 5) ADD_FAILURE() << error;
        }
    }
    std::printf(
        "DDA vs brute force (double, %d x %d x %d dual cells): %d random rays checked (%d miss "
        "the grid, %d redrawn as near-degenerate), %lld cells compared, %d mismatches (bound 0), "
        "%.2f s\n",
        test_grid.upper.x - test_grid.lower.x, test_grid.upper.y - test_grid.lower.y,
        test_grid.upper.z - test_grid.lower.z, rays, missed, redrawn, (long long)cells, mismatches,
        timer.seconds());
    EXPECT_EQ(mismatches, 0);
}

TEST(Dda, RandomRaysInFloatVisitTheBruteForceCells) {
    // A grid with an offset lower corner, and the DDA in float on rays rounded to float.
    const DualGrid grid{{2, -3, 0}, {9, 4, 6}};
    std::mt19937_64 rng(77);
    const int rays = 2000;
    int mismatches = 0;
    std::int64_t cells = 0;
    for (int n = 0; n < rays; ++n) {
        DdaRay<double> ray;
        do {
            ray = random_ray(rng, grid);
            ray.origin = glm::dvec3(glm::vec3(ray.origin));
            ray.direction = glm::dvec3(glm::vec3(ray.direction));
            ray.t_min = double(float(ray.t_min));
            ray.t_max = double(float(ray.t_max));
        } while (smallest_crossing_gap(grid, ray) * glm::length(ray.direction) < 4 * step_cells);
        const std::string error = compare_with_brute_force<float>(grid, ray, &cells);
        if (!error.empty() && ++mismatches <= 5) ADD_FAILURE() << error;
    }
    std::printf(
        "DDA vs brute force (float): %d random rays, %lld cells compared, %d mismatches "
        "(bound 0)\n",
        rays, (long long)cells, mismatches);
    EXPECT_EQ(mismatches, 0);
}

/// The special rays: each is compared with the brute force under the rule at the top.
struct SpecialRays {
    std::vector<std::pair<std::string, DdaRay<double>>> rays;
    void add(const std::string& kind, const glm::dvec3& o, const glm::dvec3& d, double t_min = 0.0,
             double t_max = infinity) {
        rays.push_back({kind, DdaRay<double>{o, d, t_min, t_max}});
    }
};

SpecialRays special_rays() {
    SpecialRays s;
    const glm::dvec3 lo = test_grid.box_min<double>(), hi = test_grid.box_max<double>();
    // Axis-parallel, with each combination of +0 and -0 in the other components, from inside,
    // from a face, along a face plane, along an edge line, in the box's faces, from outside.
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (const double sign : {1.0, -1.0})
            for (const double zero_b : {0.0, -0.0})
                for (const double zero_c : {0.0, -0.0}) {
                    glm::dvec3 d;
                    d[a] = sign;
                    d[b] = zero_b;
                    d[c] = zero_c;
                    const auto at = [&](double x_a, double x_b, double x_c) {
                        glm::dvec3 p;
                        p[a] = x_a;
                        p[b] = x_b;
                        p[c] = x_c;
                        return p;
                    };
                    s.add("axis-parallel inside", at(2.3, 1.7, 3.1), d);
                    s.add("axis-parallel from a face", at(3.5, 1.7, 3.1), d);
                    s.add("axis-parallel in a face plane", at(2.3, 2.5, 3.1), d);
                    s.add("axis-parallel along an edge", at(2.3, 2.5, 3.5), d);
                    s.add("axis-parallel from a corner", at(3.5, 2.5, 3.5), d);
                    s.add("axis-parallel in the box's lower face", at(2.3, lo[b], 1.1), d);
                    s.add("axis-parallel in the box's upper face", at(2.3, hi[b], 1.1), d);
                    s.add("axis-parallel along the box's edge", at(2.3, hi[b], lo[c]), d);
                    s.add("axis-parallel from outside", at(sign > 0 ? -4.0 : 20.0, 1.7, 3.1), d);
                    s.add("axis-parallel from the box's face",
                          at(sign > 0 ? lo[a] : hi[a], 1.7, 3.1), d);
                }
    }
    // Generic directions from origins on a face, an edge and a corner of a dual cell.
    std::mt19937_64 rng(5);
    std::normal_distribution<double> gauss;
    const glm::dvec3 starts[] = {
        {3.5, 2.13, 1.77}, {3.5, 2.5, 1.77}, {3.5, 2.5, 1.5}, {-0.5, 2.5, 1.5}, {9.5, 7.5, 6.5}};
    const char* names[] = {"from a face", "from an edge", "from a corner", "from a box edge",
                           "from the box's corner"};
    for (int n = 0; n < 5; ++n)
        for (int k = 0; k < 40; ++k) {
            DdaRay<double> ray{starts[n], glm::dvec3(gauss(rng), gauss(rng), gauss(rng))};
            // From the box's edge and corner, into the box.
            if (n == 3) ray.direction.x = std::abs(ray.direction.x);
            if (n == 4) ray.direction = -glm::abs(ray.direction);
            if (smallest_crossing_gap(test_grid, ray) < 4 * step_cells / glm::length(ray.direction))
                continue;
            s.rays.push_back({names[n], ray});
        }
    // Through edges and corners: tied crossings step at once.
    const glm::dvec3 diagonals[] = {{1, 1, 1},  {1, -1, 1}, {-1, -1, -1}, {1, 1, 0},
                                    {0, -1, 1}, {2, 1, 0},  {2, -2, 1},   {-3, 3, 3}};
    for (const glm::dvec3& d : diagonals) {
        s.add("diagonal from a corner", {2.5, 3.5, 2.5}, d);
        s.add("diagonal from outside through corners", glm::dvec3(4.5, 3.5, 3.5) - 20.0 * d, d);
    }
    // Along a face plane, generic in-plane directions (the zero component +0 or -0).
    for (int k = 0; k < 40; ++k) {
        glm::dvec3 d(gauss(rng), k % 2 ? 0.0 : -0.0, gauss(rng));
        const DdaRay<double> ray{{3.1, 3.5, 2.2}, d};
        if (smallest_crossing_gap(test_grid, ray) < 4 * step_cells / glm::length(d)) continue;
        s.rays.push_back({"along a face plane", ray});
    }
    // Very long rays: from a million cells away, and from inside out to a million.
    for (int k = 0; k < 10; ++k) {
        const glm::dvec3 u = glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng)));
        const glm::dvec3 target(4.3 + 0.1 * k, 3.2, 2.9);
        const DdaRay<double> ray{target + 1e6 * u, -u};
        if (smallest_crossing_gap(test_grid, ray) < 4 * step_cells) continue;
        s.rays.push_back({"from 1e6 cells away", ray});
        s.add("inside to 1e6 cells", target, u, 0.0, 1e6);
    }
    // Misses: beside the box, pointing away, ending before it, starting after it, empty range,
    // touching the box along an edge only.
    s.add("miss beside the box", {-1.0, 3.0, 3.0}, {0.0, 1.0, 0.0});
    s.add("miss pointing away", {-3.0, 3.0, 3.0}, {-1.0, 0.2, 0.1});
    s.add("miss ending before the box", {-3.0, 3.0, 3.0}, {1.0, 0.2, 0.1}, 0.0, 2.0);
    s.add("miss starting after the box", {-3.0, 3.0, 3.0}, {1.0, 0.2, 0.1}, 50.0);
    s.add("miss with t_min > t_max", {2.0, 3.0, 3.0}, {1.0, 0.2, 0.1}, 2.0, 1.0);
    s.add("miss touching a box edge", {lo.x - 1.0, lo.y + 1.0, 3.0}, {1.0, -1.0, 0.0});
    return s;
}

TEST(Dda, SpecialRaysVisitTheBruteForceCells) {
    const SpecialRays s = special_rays();
    int mismatches = 0;
    std::int64_t cells = 0;
    for (const auto& [kind, ray] : s.rays) {
        const std::string error = compare_with_brute_force<double>(test_grid, ray, &cells);
        if (!error.empty() && ++mismatches <= 10) ADD_FAILURE() << kind << ": " << error;
    }
    std::printf(
        "DDA vs brute force: %zu special rays checked, %lld cells compared, %d mismatches "
        "(bound 0)\n",
        s.rays.size(), (long long)cells, mismatches);
    EXPECT_EQ(mismatches, 0);
}

TEST(Dda, FacePlanesEdgesAndCornersFollowTheDocumentedSide) {
    // In the face plane y = 3.5 (+0 or -0): the cells above it, j = 3.
    for (const double zero : {0.0, -0.0})
        for (const auto& c :
             dda_cells(test_grid, DdaRay<double>{{-2.0, 3.5, 2.2}, {1.0, zero, 0.0}}))
            EXPECT_EQ(c.dual_cell.y, 3);
    // From a face, the cell the ray heads into.
    EXPECT_EQ(dda_cells(test_grid, DdaRay<double>{{3.5, 2.2, 2.2}, {1.0, 0.0, 0.0}})[0].dual_cell.x,
              3);
    EXPECT_EQ(
        dda_cells(test_grid, DdaRay<double>{{3.5, 2.2, 2.2}, {-1.0, 0.0, 0.0}})[0].dual_cell.x, 2);
    // Through corners along (1, 1, 1): every index steps at once.
    const auto diagonal = dda_cells(test_grid, DdaRay<double>{{0.5, 0.5, 0.5}, {1.0, 1.0, 1.0}});
    ASSERT_EQ(diagonal.size(), 6u);  // cells 0..5, then the z range (upper 6) ends the walk
    for (int n = 0; n < 6; ++n) {
        EXPECT_EQ(diagonal[n].dual_cell, glm::ivec3(n));
        EXPECT_EQ(diagonal[n].t_in, double(n));
        EXPECT_EQ(diagonal[n].t_out, double(n + 1));
    }
    // The visitor stops the walk.
    int visited = 0;
    walk_dual_cells(test_grid, DdaRay<double>{{-3.0, 3.0, 3.0}, {1.0, 0.0, 0.0}},
                    [&](const DualCellCrossing<double>&) {
                        return ++visited == 3 ? WalkControl::stop : WalkControl::proceed;
                    });
    EXPECT_EQ(visited, 3);
}

TEST(Dda, ALongWalkDoesNotDrift) {
    // A million cells along x through a grid of a million cells per axis: every boundary t is
    // computed from its plane, so the entry point of the last cell is as exact as the first.
    const DualGrid grid{glm::ivec3(0), glm::ivec3(1000000)};
    const DdaRay<double> ray{{0.75, 0.87, 0.61}, {1.0, 0.61, 0.29}, 0.0, 999000.0};
    const Timer timer;
    std::int64_t cells = 0;
    double max_off_plane = 0.0, max_outside = 0.0;
    glm::ivec3 previous(0);
    bool stepped_once = true;
    walk_dual_cells(grid, ray, [&](const DualCellCrossing<double>& c) {
        if (cells > 0) {
            // The entry point lies on the plane the walk stepped across.
            const glm::ivec3 step = c.dual_cell - previous;
            stepped_once = stepped_once && step.x + step.y + step.z == 1;
            const int a = step.x ? 0 : step.y ? 1 : 2;
            const double entry = ray.origin[a] + c.t_in * ray.direction[a];
            max_off_plane = std::max(max_off_plane, std::abs(entry - (c.dual_cell[a] + 0.5)));
        }
        // The middle of the range lies in the cell.
        const glm::dvec3 mid = ray.at(0.5 * (c.t_in + c.t_out)) - glm::dvec3(c.dual_cell) - 0.5;
        max_outside = std::max({max_outside, -glm::min(mid.x, glm::min(mid.y, mid.z)),
                                glm::max(mid.x, glm::max(mid.y, mid.z)) - 1.0});
        previous = c.dual_cell;
        ++cells;
        return WalkControl::proceed;
    });
    const glm::ivec3 first = glm::ivec3(glm::floor(ray.origin - 0.5)),
                     last = glm::ivec3(glm::floor(ray.at(ray.t_max) - 0.5));
    const std::int64_t expected =
        1 + std::int64_t(last.x - first.x) + (last.y - first.y) + (last.z - first.z);
    std::printf(
        "long ray: %lld cells visited (expected %lld) in %.3f s; entry points off their "
        "plane by at most %.3g cells (bound 1e-8), middles outside their cell by %.3g\n",
        (long long)cells, (long long)expected, timer.seconds(), max_off_plane,
        std::max(0.0, max_outside));
    EXPECT_EQ(cells, expected);
    EXPECT_EQ(previous, last);
    EXPECT_TRUE(stepped_once);
    EXPECT_LT(max_off_plane, 1e-8);
    EXPECT_LE(max_outside, 0.0);
}

TEST(Dda, ClipToGridHandlesZeroComponentsAndMisses) {
    const DualGrid grid{glm::ivec3(-1), glm::ivec3(4)};  // box [-0.5, 4.5]^3
    const auto seg = clip_to_grid(grid, DdaRay<double>{{-2.5, 1.0, 1.0}, {2.0, -0.0, 0.0}});
    ASSERT_TRUE(seg.has_value());
    EXPECT_EQ(seg->t_in, 1.0);
    EXPECT_EQ(seg->t_out, 3.5);
    EXPECT_FALSE(clip_to_grid(grid, DdaRay<double>{{-2.5, 5.0, 1.0}, {1.0, 0.0, 0.0}}).has_value());
    EXPECT_TRUE(clip_to_grid(grid, DdaRay<double>{{-2.5, 4.5, 1.0}, {1.0, -0.0, 0.0}}).has_value());
    // A zero direction: the origin's cell for the whole t range, or nothing.
    const auto still = dda_cells(grid, DdaRay<double>{{1.2, 2.5, 0.1}, {0.0, -0.0, 0.0}, 0.0, 5.0});
    ASSERT_EQ(still.size(), 1u);
    EXPECT_EQ(still[0].dual_cell, glm::ivec3(0, 2, -1));
    EXPECT_TRUE(dda_cells(grid, DdaRay<double>{{9.0, 2.5, 0.1}, {0.0, 0.0, 0.0}}).empty());
}

// --- The min/max grid and the two-level walk -------------------------------------------------

/// Gas (0) with a few liquid balls (fill ramp of one cell) and optionally a liquid floor.
Volume<double> blob_volume(const glm::ivec3& cells, std::mt19937_64& rng, bool with_floor) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Volume<double> volume(cells);
    for (int b = 0; b < 4; ++b) {
        const glm::dvec3 centre = glm::dvec3(cells) * glm::dvec3(unit(rng), unit(rng), unit(rng));
        const double radius = 0.5 + 4.0 * unit(rng);
        for (int k = 0; k < cells.z; ++k)
            for (int j = 0; j < cells.y; ++j)
                for (int i = 0; i < cells.x; ++i) {
                    const double d = glm::length(glm::dvec3(i, j, k) + 0.5 - centre);
                    const double fill = std::clamp(0.5 - (d - radius), 0.0, 1.0);
                    volume.set({i, j, k}, std::max(volume.value(i, j, k), fill));
                }
    }
    if (with_floor)
        for (int k = 0; k < cells.z; ++k)
            for (int j = 0; j < cells.y / 3; ++j)
                for (int i = 0; i < cells.x; ++i) volume.set({i, j, k}, 1.0);
    return volume;
}

TEST(DdaMinMaxGrid, BlockRangesAreTheRangesOfTheirCells) {
    std::mt19937_64 rng(9);
    for (const glm::ivec3 cells : {glm::ivec3(37, 30, 26), glm::ivec3(15, 7, 23), glm::ivec3(1)}) {
        Volume<double> volume = blob_volume(cells, rng, true);
        // Blobs over a ramp that grows along each axis: every corner layer moves a block's max.
        for (int k = 0; k < cells.z; ++k)
            for (int j = 0; j < cells.y; ++j)
                for (int i = 0; i < cells.x; ++i)
                    volume.set({i, j, k}, volume.value(i, j, k) + 0.01 * (i + 1.5 * j + 2.25 * k));
        MinMaxGrid<double> blocks(volume);
        for (int pass = 0; pass < 2; ++pass) {
            const DualGrid grid = volume.dual_grid();
            const glm::ivec3 expected_blocks = (grid.upper - grid.lower + 7) / 8;
            ASSERT_EQ(blocks.blocks(), expected_blocks);
            for (int bz = 0; bz < expected_blocks.z; ++bz)
                for (int by = 0; by < expected_blocks.y; ++by)
                    for (int bx = 0; bx < expected_blocks.x; ++bx) {
                        const glm::ivec3 b(bx, by, bz);
                        ValueRange<double> r{infinity, -infinity};
                        const DualGrid in = blocks.block_cells(b);
                        for (int k = in.lower.z; k < in.upper.z; ++k)
                            for (int j = in.lower.y; j < in.upper.y; ++j)
                                for (int i = in.lower.x; i < in.upper.x; ++i) {
                                    EXPECT_EQ(blocks.block_of({i, j, k}), b);
                                    const auto c = value_range(volume.corners({i, j, k}));
                                    r.min = std::min(r.min, c.min);
                                    r.max = std::max(r.max, c.max);
                                }
                        EXPECT_EQ(blocks.range(b).min, r.min);
                        EXPECT_EQ(blocks.range(b).max, r.max);
                    }
            // A rebuild after a change sees it.
            volume.set(cells / 2, 0.75);
            blocks.rebuild(volume);
        }
    }
}

/// On random fields and random rays: the cells whose corner range contains iso, with their t
/// ranges, and the first such cell are identical with and without the skip; every cell the
/// two-level walk visits is one the plain walk visits, with the same t range (bitwise). Stepping
/// over the cells that are not candidates inside the walk visits exactly the candidates.
template <class T>
void check_block_skipping(const char* precision, int rays_per_field) {
    using Crossing = DualCellCrossing<T>;
    const Timer timer;
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int rays_checked = 0, rays_with_candidates = 0, mismatches = 0;
    std::int64_t plain_cells = 0, skipping_cells = 0, blocks_skipped = 0, blocks_entered = 0;
    for (int field = 0; field < 6; ++field) {
        const glm::ivec3 cells(37 + field, 30, 26 - field);
        Volume<double> volume = blob_volume(cells, rng, field % 2 == 1);
        if (field == 5) {
            // Noise: no block can be skipped.
            for (int k = 0; k < cells.z; ++k)
                for (int j = 0; j < cells.y; ++j)
                    for (int i = 0; i < cells.x; ++i) volume.set({i, j, k}, unit(rng));
        }
        const Volume<T> volume_t(cells, volume.values());
        const T iso = field == 2 ? T(0.25) : T(0.5);
        const MinMaxGrid<T> blocks(volume_t);
        const DualGrid grid = volume_t.dual_grid();
        const auto candidate = [&](const Crossing& c) {
            return value_range(volume_t.corners(c.dual_cell)).contains(iso);
        };
        const auto same = [](const Crossing& a, const Crossing& b) {
            return a.dual_cell == b.dual_cell && a.t_in == b.t_in && a.t_out == b.t_out;
        };
        for (int n = 0; n < rays_per_field; ++n) {
            DdaRay<double> r = random_ray(rng, grid);
            if (n % 50 == 0) r.direction = glm::dvec3(1.0, 0.0, -0.0);  // axis-parallel
            if (n % 50 == 1) r.origin = glm::dvec3(7.5, 15.5, 7.5);     // a block corner
            if (n % 50 == 2) {
                // Through cell edges: x and y planes are met at the same t at every step.
                r.origin = glm::dvec3(-3.0, -2.0, 0.25 + 0.5 * (n % 40));
                r.direction = glm::dvec3(1.0, 1.0, 0.375);
            }
            const DdaRay<T> ray{glm::vec<3, T>(r.origin), glm::vec<3, T>(r.direction), T(r.t_min),
                                T(r.t_max)};
            std::vector<Crossing> plain, skipping, first;
            walk_dual_cells(grid, ray, [&](const Crossing& c) {
                plain.push_back(c);
                return WalkControl::proceed;
            });
            const WalkCounts counts = walk_dual_cells(blocks, iso, ray, [&](const Crossing& c) {
                skipping.push_back(c);
                return WalkControl::proceed;
            });
            // Stepping over the cells that are not candidates inside the walk.
            std::vector<Crossing> stepped_over;
            const WalkCounts skip_counts = walk_dual_cells(
                blocks, iso, ray,
                [&](const glm::ivec3& d) {
                    return !value_range(volume_t.corners(d)).contains(iso);
                },
                [&](const Crossing& c) {
                    stepped_over.push_back(c);
                    return WalkControl::proceed;
                });
            // Stopping at the first candidate.
            walk_dual_cells(blocks, iso, ray, [&](const Crossing& c) {
                if (!candidate(c)) return WalkControl::proceed;
                first.push_back(c);
                return WalkControl::stop;
            });
            plain_cells += std::int64_t(plain.size());
            skipping_cells += counts.dual_cells;
            blocks_skipped += counts.blocks_skipped;
            blocks_entered += counts.blocks_entered;

            std::size_t p = 0;
            bool subsequence = true;
            for (const Crossing& c : skipping) {
                while (p < plain.size() && !same(plain[p], c)) ++p;
                if (p == plain.size()) {
                    subsequence = false;
                    break;
                }
                ++p;
            }
            std::vector<Crossing> plain_candidates, skipping_candidates;
            std::copy_if(plain.begin(), plain.end(), std::back_inserter(plain_candidates),
                         candidate);
            std::copy_if(skipping.begin(), skipping.end(), std::back_inserter(skipping_candidates),
                         candidate);
            const bool equal =
                std::equal(plain_candidates.begin(), plain_candidates.end(),
                           skipping_candidates.begin(), skipping_candidates.end(), same);
            // The cells stepped over are counted as visited ones are.
            const bool skip_equal = std::equal(plain_candidates.begin(), plain_candidates.end(),
                                               stepped_over.begin(), stepped_over.end(), same) &&
                                    skip_counts.dual_cells == counts.dual_cells &&
                                    skip_counts.blocks_entered == counts.blocks_entered;
            const bool first_equal = plain_candidates.empty()
                                         ? first.empty()
                                         : first.size() == 1 && same(first[0], plain_candidates[0]);
            ++rays_checked;
            if (!plain_candidates.empty()) ++rays_with_candidates;
            if (!(subsequence && equal && skip_equal && first_equal) && ++mismatches <= 5)
                ADD_FAILURE() << precision << " field " << field << " " << describe(r)
                              << ": subsequence " << subsequence << ", candidates equal " << equal
                              << ", stepping over the rest equal " << skip_equal << ", first equal "
                              << first_equal;
        }
    }
    std::printf(
        "two-level DDA (%s): %d rays on 6 fields (%d with candidate cells), %d mismatches "
        "(bound 0); cells visited %lld plain, %lld skipping (%.1f%%), blocks entered %lld, "
        "skipped %lld, %.2f s\n",
        precision, rays_checked, rays_with_candidates, mismatches, (long long)plain_cells,
        (long long)skipping_cells, 100.0 * double(skipping_cells) / double(plain_cells),
        (long long)blocks_entered, (long long)blocks_skipped, timer.seconds());
    EXPECT_EQ(mismatches, 0);
    EXPECT_LT(skipping_cells, plain_cells);
}

TEST(DdaMinMaxGrid, SkippingBlocksKeepsEveryCandidateCell) {
    check_block_skipping<double>("double", 1000);
}

TEST(DdaMinMaxGrid, SkippingBlocksKeepsEveryCandidateCellInFloat) {
    check_block_skipping<float>("float", 500);
}

}  // namespace
}  // namespace lbmtrace::render
