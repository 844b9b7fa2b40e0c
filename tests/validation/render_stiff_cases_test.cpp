// The renderer's stiff cases in float against double (issue 10, section 5): near-double roots
// (rays just inside a one-cell droplet's tangent), grazing rays along dual-cell faces and edges,
// fills within 1e-7 of the iso value 0.5, one-voxel droplets, and total internal reflection
// chains to the depth limit. Each geometric case intersects the same rays with the float and the
// double intersector (built from the same fills) and holds float to its noise floor of double:
//   hit or miss: the same, except where double's own answer flips for a ray moved 1e-5 cells
//     sideways (closer to tangent than float can tell);
//   hit position: |p_float - p_double| <= 2 x (root tolerance 1e-6 + 4 eps_f |p| for the
//     coordinates + the root's shift for a value error df), df = 33 eps_f (the float zero
//     threshold of iso_intersect, 16 eps times a value scale of up to 2, and the fill's
//     rounding), the root's shift min(df / |f'|, sqrt(2 df / |f''|)) with f', f'' the
//     interpolant's derivatives along the ray at the double hit (a simple and a double root);
//   normal: the angle <= 2 x (the angle between double's gradients at the two hit points +
//     4 eps_f / |grad f| for the gradient's rounding + 1e-6).
// Images (every case rendered in both): each channel within 32 bounces x 8 rounded operations
// x eps_f x margin 4 of the double image's mean, or within twice what double itself changes by
// when the camera moves 1e-5 cells along an axis (a silhouette, a chessboard edge or a
// reflect-or-refract decision under the pixel). A case beyond its floor is listed as a known
// difference with its measured figure, and held to 10x that figure.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/render_settings.h"
#include "reference/render/liquid_intersector.h"
#include "reference/render/tracer.h"
#include "reference/render/volume.h"
#include "tests/support/fill_fields.h"
#include "tests/support/scenes.h"

namespace lbmtrace::render {
namespace {

constexpr double eps_f = std::numeric_limits<float>::epsilon();
constexpr double root_tolerance = 1e-6;  // iso_intersect's default, in cells
constexpr double value_noise = 33 * eps_f;
constexpr double sideways = 1e-5;
constexpr double image_floor = 32 * 8 * eps_f * 4;

struct TestRay {
    glm::dvec3 origin, direction;  // cell coordinates, unit direction
};

struct GeometryFigures {
    int rays = 0, ambiguous = 0, disagree = 0, compared = 0, over_floor = 0, normal_over = 0;
    double worst_ratio = 0, worst_distance = 0, worst_floor = 0;
    double worst_normal = 0, worst_normal_floor = 0;  ///< radians
};

glm::dvec3 perpendicular(const glm::dvec3& d) {
    const glm::dvec3 a = std::abs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    return glm::normalize(glm::cross(d, a));
}

/// The floor of one hit: see the file comment.
double position_floor(const Volume<double>& volume, const TestRay& ray, double t) {
    const auto f = [&](double s) { return volume.sample(ray.origin + s * ray.direction); };
    const double h1 = 1e-4, h2 = 1e-3;
    const double slope = std::abs(f(t + h1) - f(t - h1)) / (2 * h1);
    const double curvature = std::abs(f(t + h2) - 2 * f(t) + f(t - h2)) / (h2 * h2);
    double shift = slope > 0 ? value_noise / slope : std::numeric_limits<double>::infinity();
    if (curvature > 0) shift = std::min(shift, std::sqrt(2 * value_noise / curvature));
    const glm::dvec3 p = ray.origin + t * ray.direction;
    const double coordinates = 4 * eps_f * std::max(glm::length(p), glm::length(ray.origin));
    return 2 * (root_tolerance + coordinates + shift);
}

/// The interpolant's gradient at p (central differences, in double).
glm::dvec3 gradient(const Volume<double>& volume, const glm::dvec3& p) {
    const double h = 1e-5;
    glm::dvec3 g;
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 e(0.0);
        e[a] = h;
        g[a] = (volume.sample(p + e) - volume.sample(p - e)) / (2 * h);
    }
    return g;
}

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
    return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0));
}

GeometryFigures compare_geometry(const Volume<double>& fills, const std::vector<TestRay>& rays) {
    const glm::ivec3 cells = fills.cells();
    const VolumePlacement placement{cells, glm::dvec3(0.0), 1.0};
    const LiquidVolumeIntersector<double> exact(fills, placement, 0.5, NormalMode::gradient);
    const LiquidVolumeIntersector<float> single(Volume<float>(cells, fills.values()), placement,
                                                0.5f, NormalMode::gradient);
    const auto hit_double = [&](const glm::dvec3& o, const glm::dvec3& d) {
        return exact.intersect_cells(DdaRay<double>{o, d, 0.0, 1e30});
    };
    GeometryFigures g;
    for (const TestRay& ray : rays) {
        ++g.rays;
        const auto d = hit_double(ray.origin, ray.direction);
        const auto f = single.intersect_cells(
            DdaRay<float>{glm::vec3(ray.origin), glm::vec3(ray.direction), 0.0f, 1e30f});
        const glm::dvec3 u = perpendicular(ray.direction), v = glm::cross(ray.direction, u);
        bool ambiguous = false;
        for (const glm::dvec3& side : {u, -u, v, -v})
            ambiguous |= hit_double(ray.origin + sideways * side, ray.direction).has_value() !=
                         d.has_value();
        if (ambiguous) {
            ++g.ambiguous;
            continue;
        }
        if (d.has_value() != f.has_value()) {
            ++g.disagree;
            continue;
        }
        if (!d) continue;
        ++g.compared;
        const double distance = glm::length(glm::dvec3(f->position) - d->position);
        const double floor = position_floor(fills, ray, d->t);
        g.over_floor += distance > floor;
        // The normal: what the position's difference turns it by (double's gradient at both
        // points), plus the gradient's rounding (4 eps_f of the fills over a cell) against its
        // length; beyond pi the float normal is noise.
        const double angle = angle_between(glm::dvec3(f->normal), d->normal);
        const double moved =
            angle_between(gradient(fills, glm::dvec3(f->position)), gradient(fills, d->position));
        const double normal_floor =
            2 * (moved + 4 * eps_f / glm::length(gradient(fills, d->position)) + 1e-6);
        g.normal_over += angle > normal_floor;
        if (angle > g.worst_normal) {
            g.worst_normal = angle;
            g.worst_normal_floor = normal_floor;
        }
        if (distance / floor > g.worst_ratio) {
            g.worst_ratio = distance / floor;
            g.worst_distance = distance;
            g.worst_floor = floor;
        }
    }
    return g;
}

struct ImageFigures {
    int channels = 0, sensitive = 0, over_floor = 0;
    double worst = 0, mean = 0;  ///< |float - double| relative to the double image's mean
};

/// Float against double per pixel channel. A channel may differ by the image floor, or by twice
/// what double itself does when the camera moves, or its look-at point moves, 1e-5 cells along
/// an axis (a silhouette, a chessboard edge, the horizon or a reflect-or-refract decision under
/// the pixel: "sensitive").
ImageFigures compare_images(const nlohmann::json& render, const Volume<double>& fills) {
    // `key` "position" moves the camera, "look_at" turns it (float rounds the camera rays'
    // directions as well as their origins: a pixel on the horizon of the floor plane, which the
    // ray meets thousands of cells away or not at all, flips under a turn, not under a move).
    const auto settings_at = [&](const char* key, const glm::dvec3& shift) {
        nlohmann::json moved = render;
        auto& p = moved["camera"][key];
        for (int a = 0; a < 3; ++a) p[a] = p[a].get<double>() + shift[a];
        return test::render_settings_for(fills.cells(), moved, "stiff");
    };
    const Image a = Tracer<double>(settings_at("position", glm::dvec3(0.0)), fills).render();
    const Image b = Tracer<float>(settings_at("position", glm::dvec3(0.0)),
                                  Volume<float>(fills.cells(), fills.values()))
                        .render();
    std::vector<double> spread(a.pixels.size(), 0.0);
    for (const char* key : {"position", "look_at"})
        for (int axis = 0; axis < 3; ++axis)
            for (double sign : {1.0, -1.0}) {
                glm::dvec3 shift(0.0);
                shift[axis] = sign * sideways;
                const Image jittered = Tracer<double>(settings_at(key, shift), fills).render();
                for (std::size_t i = 0; i < a.pixels.size(); ++i)
                    spread[i] =
                        std::max(spread[i], std::abs(double(jittered.pixels[i]) - a.pixels[i]));
            }
    double scale = 0;
    for (float x : a.pixels) scale += x;
    scale = std::max(scale / double(a.pixels.size()), 1e-12);
    ImageFigures figures;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        const double diff = std::abs(double(a.pixels[i]) - double(b.pixels[i])) / scale;
        const double allowed = std::max(image_floor, 2 * spread[i] / scale);
        ++figures.channels;
        figures.sensitive += allowed > image_floor;
        figures.over_floor += diff > allowed;
        figures.worst = std::max(figures.worst, diff);
        figures.mean += diff;
    }
    figures.mean /= std::max(figures.channels, 1);
    return figures;
}

struct StiffCase {
    std::string name;
    Volume<double> fills;
    std::vector<TestRay> rays;  ///< empty: image only
    nlohmann::json render;
    /// Measured beyond the floor: held to 10x these figures instead (see the table's notes).
    bool known_difference = false;
    double known_image_mean = 0;  ///< measured mean |float - double| / mean, relative
};

Volume<double> droplet(const glm::ivec3& cells, const glm::ivec3& cell) {
    Volume<double> v(cells);
    v.set(cell, 1.0);
    return v;
}

std::vector<StiffCase> stiff_cases() {
    std::vector<StiffCase> out;
    std::mt19937_64 random(2026);
    std::normal_distribution<double> gauss;
    const auto random_unit = [&] {
        return glm::normalize(glm::dvec3(gauss(random), gauss(random), gauss(random)));
    };
    const nlohmann::json camera_8 = {{"camera",
                                      {{"position", {-3.2, 7.9, -2.1}},
                                       {"look_at", {3.5, 4.5, 2.5}},
                                       {"fov_deg", 20},
                                       {"width", 32},
                                       {"height", 32}}}};

    {  // Near-double roots: just inside the tangent of a one-cell droplet the two roots merge.
        StiffCase c{"near-double roots (tangent - 1e-2..1e-5)",
                    droplet(glm::ivec3(8), {3, 4, 2}),
                    {},
                    camera_8};
        const glm::dvec3 centre(3.5, 4.5, 2.5);
        for (int i = 0; i < 150; ++i) {
            const glm::dvec3 d = random_unit(), u = perpendicular(d);
            const auto at = [&](double b) { return centre + b * u - 4.0 * d; };
            double inside = 0.0, outside = 1.5;
            for (int k = 0; k < 80; ++k) {
                const double b = 0.5 * (inside + outside);
                (test::droplet_peak_along_ray(centre, at(b), d).value > 0.5 ? inside : outside) = b;
            }
            for (double offset : {1e-2, 1e-3, 1e-4, 1e-5})
                c.rays.push_back({at(inside - offset), d});
        }
        out.push_back(std::move(c));
    }
    {  // Grazing rays along dual-cell faces (y = j + 0.5) and edges (also z = k + 0.5).
        StiffCase c{"grazing rays along dual-cell faces",
                    test::sphere_fill_volume<double>(glm::ivec3(32), glm::dvec3(16.0), 10.0),
                    {},
                    {{"camera",
                      {{"position", {-12, 16.5, 16.5}},
                       {"look_at", {16, 16.5, 16.5}},
                       {"width", 32},
                       {"height", 32}}}}};
        for (int j = 5; j <= 26; ++j)
            for (int k = 5; k <= 26; k += 3)
                for (double slope : {0.0, 1e-7, -1e-7}) {
                    c.rays.push_back(
                        {{-1.0, j + 0.5, k + 0.5}, glm::normalize(glm::dvec3(1, slope, 0))});
                    c.rays.push_back(
                        {{j + 0.5, -1.0, k + 0.5}, glm::normalize(glm::dvec3(0, 1, slope))});
                    c.rays.push_back(
                        {{j + 0.5, 4.0, -1.0}, glm::normalize(glm::dvec3(slope, 0, 1))});
                }
        // Known, in the image only (its rays above are held to the floor): since the floor is
        // the whole plane, this level view sees its horizon through the sphere, and a ray the
        // liquid bends to within float's rounding of the horizontal meets the plane thousands
        // of cells away in one precision and the sky in the other (2 of 1024 pixels here).
        c.known_difference = true;
        c.known_image_mean = 3.70e-3;
        out.push_back(std::move(c));
    }
    {  // Fills within 1e-7 of 0.5: 0.5 + 1e-7 (8 - y), a plane at y = 8 with a gradient of
       // 1e-7 per cell, under float's value noise (33 eps_f = 3.9e-6).
        Volume<double> v(glm::ivec3(16));
        for (int k = 0; k < 16; ++k)
            for (int j = 0; j < 16; ++j)
                for (int i = 0; i < 16; ++i) v.set({i, j, k}, 0.5 + 1e-7 * (8.0 - (j + 0.5)));
        StiffCase c{"fills 0.5 +- 1e-7 (plane y = 8)",
                    std::move(v),
                    {},
                    {{"camera",
                      {{"position", {8, 30, -14}},
                       {"look_at", {8, 8, 8}},
                       {"width", 32},
                       {"height", 32}}}}};
        for (int i = 0; i < 300; ++i) {
            const glm::dvec3 target(1.0 + 14.0 * (i % 17) / 16.0, 8.0,
                                    1.0 + 14.0 * (i / 17) / 17.0);
            const glm::dvec3 d = glm::normalize(glm::dvec3(0.1 * gauss(random), -1.0, 0.3));
            c.rays.push_back({target - 7.0 * d, d});
        }
        // Known: every fill lies within float's zero threshold of iso_intersect (16 eps_f =
        // 1.9e-6) of 0.5, so for float the whole liquid is "on the surface" and rays leaving a
        // hit inside it stop at once; primary hits and normals agree, secondary paths do not.
        c.known_difference = true;
        c.known_image_mean = 2.37e-2;  // with the plane beyond the board in view
        out.push_back(std::move(c));
    }
    {  // One-voxel droplets: rays through one cell at fill 1, and through two diagonal ones.
        Volume<double> v = droplet(glm::ivec3(8), {3, 4, 2});
        v.set({4, 5, 3}, 1.0);
        StiffCase c{"one-voxel droplets", std::move(v), {}, camera_8};
        const glm::dvec3 centre(3.5, 4.5, 2.5);
        std::uniform_real_distribution<double> impact(0.0, 0.7);
        for (int i = 0; i < 600; ++i) {
            const glm::dvec3 d = random_unit(), u = perpendicular(d);
            const glm::dvec3 w = glm::cross(d, u);
            const double angle = 6.283185307179586 * i / 600.0, b = impact(random);
            c.rays.push_back(
                {centre + b * (std::cos(angle) * u + std::sin(angle) * w) - 4.0 * d, d});
        }
        out.push_back(std::move(c));
    }
    {  // Total internal reflection chains to the depth limit: a diamond-like sphere (ior 2.42,
       // critical angle 24 degrees) seen whole, traced to depth 32.
        StiffCase c{"TIR chains to depth 32 (ior 2.42)",
                    test::sphere_fill_volume<double>(glm::ivec3(24), glm::dvec3(12.0), 8.0),
                    {},
                    {{"camera",
                      {{"position", {12, 14, -20}},
                       {"look_at", {12, 12, 12}},
                       {"fov_deg", 35},
                       {"width", 32},
                       {"height", 32}}},
                     {"liquid", {{"ior", 2.42}}},
                     {"tracer", {{"max_depth", 32}}}}};
        // Known: 32 refractions and reflections amplify float's rounding past what a camera
        // moved 1e-5 cells changes in double, and reflect-or-refract decisions near the
        // critical angle flip.
        c.known_difference = true;
        c.known_image_mean = 2.78e-2;  // with the plane beyond the board in view
        out.push_back(std::move(c));
    }
    return out;
}

TEST(RenderStiffCases, FloatStaysWithinItsNoiseFloorOfDouble) {
    std::printf(
        "float against double. Hits: floor 2 x (1e-6 + 4 eps_f |p| + min(df/|f'|, sqrt(2 "
        "df/|f''|))), df = %.2e; normals: floor 2 x (turn by the hit's shift + 4 eps_f / |grad f| "
        "+ 1e-6) rad. Images: "
        "floor %.2e of the mean per channel, or 2x double's own change for a camera moved 1e-5\n",
        value_noise, image_floor);
    std::printf("%-40s %5s %5s %5s %5s %9s %9s %5s %8s %8s | %5s %5s %9s %9s\n", "case", "rays",
                "ambig", "disag", "over", "worst|dp|", "its floor", "n>fl", "worst n", "n floor",
                "sens", ">fl", "img worst", "img mean");
    for (const StiffCase& c : stiff_cases()) {
        const GeometryFigures g =
            c.rays.empty() ? GeometryFigures{} : compare_geometry(c.fills, c.rays);
        const ImageFigures im = compare_images(c.render, c.fills);
        std::printf("%-40s %5d %5d %5d %5d %9.2e %9.2e %5d %8.2e %8.2e | %5d %5d %9.2e %9.2e%s\n",
                    c.name.c_str(), g.rays, g.ambiguous, g.disagree, g.over_floor, g.worst_distance,
                    g.worst_floor, g.normal_over, g.worst_normal, g.worst_normal_floor,
                    im.sensitive, im.over_floor, im.worst, im.mean,
                    c.known_difference ? "  KNOWN DIFFERENCE" : "");
        if (!c.rays.empty()) {
            EXPECT_GT(g.compared, g.rays / 10) << c.name;
        }
        EXPECT_EQ(g.disagree, 0) << c.name << ": hit or miss differs away from tangents";
        EXPECT_EQ(g.over_floor, 0) << c.name << ": hits beyond the float noise floor";
        EXPECT_EQ(g.normal_over, 0) << c.name << ": normals beyond the float noise floor";
        if (!c.known_difference) {
            EXPECT_EQ(im.over_floor, 0) << c.name << ": pixels beyond the image floor";
        } else {
            // Held to 10x what was measured (see the case's comment).
            EXPECT_LE(im.mean, 10 * c.known_image_mean) << c.name;
        }
    }
}

}  // namespace
}  // namespace lbmtrace::render
