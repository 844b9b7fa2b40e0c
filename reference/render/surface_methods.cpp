#include "reference/render/surface_methods.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "common/timing.h"

namespace lbmtrace::render {

template <class T>
CastSurface<T>::CastSurface(const LiquidVolumeIntersector<T>& exact,
                            const CastSettings<T>& settings)
    : exact_(exact), settings_(settings) {
    check_cast_settings(settings);  // once here, where a bad one is the caller's error
}

template <class T>
std::optional<LiquidHit> CastSurface<T>::intersect(const glm::dvec3& origin,
                                                   const glm::dvec3& direction, double t_near,
                                                   double t_far) const {
    using Vec3 = glm::vec<3, T>;
    const VolumePlacement& placement = exact_.placement();
    DdaRay<T> ray;
    ray.origin = exact_.to_cells(origin);
    ray.direction = Vec3(direction / placement.cell_size);
    ray.t_min = T(t_near);
    ray.t_max = T(t_far);
    const CastHit<T> hit = cast_ray(exact_.volume(), exact_.iso(), ray, settings_);
    if (!hit.hit) return std::nullopt;
    const double t = std::clamp(double(hit.t), t_near, t_far);
    return LiquidHit{t, fallback_normal(glm::dvec3(hit.normal), direction, hit.starts_inside),
                     hit.starts_inside};
}

template <class T>
MeshSurface<T>::MeshSurface(const LiquidVolumeIntersector<T>& exact, const EmbreeDevice& device,
                            int refine, NormalMode normals)
    : exact_(exact) {
    MarchingCubesSettings settings;
    settings.iso = double(exact.iso());
    settings.refine = refine;
    settings.normals = normals;
    mesh_ = marching_cubes(exact.volume(), settings, &stats_.extraction);
    Stopwatch bvh;
    scene_ = std::make_unique<EmbreeMeshScene>(device, mesh_.positions, mesh_.triangles);
    stats_.bvh_seconds = bvh.seconds();
    stats_.vertices = mesh_.positions.size();
    stats_.triangles = mesh_.triangles.size();
}

template <class T>
MeshSurface<T>::~MeshSurface() = default;

template <class T>
std::optional<LiquidHit> MeshSurface<T>::intersect(const glm::dvec3& origin,
                                                   const glm::dvec3& direction, double t_near,
                                                   double t_far) const {
    const VolumePlacement& placement = exact_.placement();
    SceneRay ray;
    ray.origin = placement.to_cells(origin);
    ray.direction = direction / placement.cell_size;
    ray.t_min = t_near;
    ray.t_max = t_far;
    const std::optional<MeshHit> hit = scene_->intersect(ray);
    if (!hit) return std::nullopt;
    const glm::uvec3 corners = mesh_.triangles[hit->triangle];
    const glm::dvec3 p0(mesh_.positions[corners[0]]), p1(mesh_.positions[corners[1]]),
        p2(mesh_.positions[corners[2]]);
    const glm::dvec3 outward = glm::cross(p1 - p0, p2 - p0);  // counter-clockwise from outside
    const double along = glm::dot(ray.direction, outward);
    double t = hit->t;
    if (along != 0.0) t = glm::dot(p0 - ray.origin, outward) / along;
    t = std::clamp(t, t_near, t_far);
    const bool starts_inside = along > 0.0;
    const double w1 = hit->u, w2 = hit->v, w0 = 1.0 - w1 - w2;
    glm::dvec3 normal = w0 * glm::dvec3(mesh_.normals[corners[0]]) +
                        w1 * glm::dvec3(mesh_.normals[corners[1]]) +
                        w2 * glm::dvec3(mesh_.normals[corners[2]]);
    const double length = glm::length(normal);
    if (length > 1e-12) {
        normal /= length;
    } else {
        const double area2 = glm::length(outward);
        normal = area2 > 0.0 ? outward / area2 : glm::dvec3(0.0);
    }
    return LiquidHit{t, fallback_normal(normal, direction, starts_inside), starts_inside};
}

template class CastSurface<float>;
template class CastSurface<double>;
template class MeshSurface<float>;
template class MeshSurface<double>;

}  // namespace lbmtrace::render
