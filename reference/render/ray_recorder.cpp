#include "reference/render/ray_recorder.h"

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "reference/render/dda.h"
#include "reference/render/iso_intersect.h"
#include "reference/render/optics.h"

namespace lbmtrace::render {

namespace {

/// tracer.cpp's min_offset_cosine: below it origins move along the normal.
constexpr double min_offset_cosine = 0.01;

const char* root_kind_name(RootKind kind) {
    switch (kind) {
        case RootKind::none:
            return "none";
        case RootKind::at_start:
            return "at_start";
        case RootKind::crossing:
            return "crossing";
        case RootKind::tangent:
            return "tangent";
    }
    return "?";
}

RayEvent event(RayEventKind kind, int level) {
    RayEvent e;
    e.kind = kind;
    e.level = level;
    return e;
}

}  // namespace

template <class T>
RayRecorder<T>::RayRecorder(const Tracer<T>& tracer, std::size_t max_events)
    : tracer_(tracer), max_events_(max_events) {
    // The tracer's own scene, built the way Tracer's constructor builds it.
    const RenderSettings& settings = tracer_.settings();
    SceneGeometry geometry = scene_geometry(settings);
    LiquidIntersector callback;
    if (tracer_.liquid()) {
        callback = tracer_.liquid()->callback();
        if (!geometry.liquid_box) {
            geometry.liquid_box = std::pair{settings.volume.box_min(), settings.volume.box_max()};
        }
    } else {
        geometry.liquid_box.reset();
    }
    device_ = std::make_unique<EmbreeDevice>();
    scene_ = std::make_unique<EmbreeScene>(*device_, geometry, std::move(callback));
}

template <class T>
RayRecorder<T>::~RayRecorder() = default;

template <class T>
glm::dvec3 RayRecorder<T>::leave(const glm::dvec3& point, const glm::dvec3& side_normal,
                                 const glm::dvec3& direction) const {
    const double offset = tracer_.offset();
    const double cosine = glm::dot(direction, side_normal);
    if (cosine >= min_offset_cosine) return point + (offset / cosine) * direction;
    return point + offset * side_normal;
}

template <class T>
Hit RayRecorder<T>::intersect_recording(const Ray& ray, int level, BoundedRayLog& events) const {
    using Vec3 = glm::vec<3, T>;
    const LiquidVolumeIntersector<T>* liquid = tracer_.liquid();
    LiquidIntersector recording;
    if (liquid) {
        recording = [&, liquid](const glm::dvec3& origin, const glm::dvec3& direction,
                                double t_near, double t_far) -> std::optional<LiquidHit> {
            // The walk of LiquidVolumeIntersector::intersect_cells, step by step.
            DdaRay<T> r;
            r.origin = liquid->to_cells(origin);
            r.direction = Vec3(direction / liquid->placement().cell_size);
            r.t_min = T(t_near);
            r.t_max = T(t_far);
            const Volume<T>& volume = liquid->volume();
            const T iso = liquid->iso();
            std::optional<T> root_t;
            walk_dual_cells(liquid->min_max_grid(), iso, r, [&](const DualCellCrossing<T>& c) {
                const std::array<T, 8> corners = volume.corners(c.dual_cell);
                RayEvent cell = event(RayEventKind::dual_cell, level);
                cell.cell = c.dual_cell;
                cell.t_in = double(c.t_in);
                cell.t_out = double(c.t_out);
                for (std::size_t i = 0; i < 8; ++i) cell.corners[i] = double(corners[i]);
                cell.candidate = value_range(corners).contains(iso);
                events.push_back(cell);
                if (!cell.candidate) return WalkControl::proceed;
                const Vec3 local = r.at(c.t_in) - Volume<T>::dual_cell_origin(c.dual_cell);
                const IsoIntersection<T> root =
                    iso_intersect(corners, iso, local, r.direction, T(0), c.t_out - c.t_in);
                if (!root.hit()) return WalkControl::proceed;
                root_t = c.t_in + root.t;
                RayEvent found = event(RayEventKind::root, level);
                found.cell = c.dual_cell;
                found.t = double(*root_t);
                found.detail = root_kind_name(root.kind);
                events.push_back(found);
                return WalkControl::stop;
            });
            // What the tracer gets, exactly.
            const std::optional<LiquidHit> hit =
                liquid->intersect(origin, direction, t_near, t_far);
            if (hit.has_value() != root_t.has_value() || (hit && double(*root_t) != hit->t)) {
                RayEvent note = event(RayEventKind::note, level);
                note.detail = fmt::format(
                    "the recorded walk found {} but the tracer's intersector {}",
                    root_t ? fmt::format("a root at t {:.17g}", double(*root_t)) : "no root",
                    hit ? fmt::format("a hit at t {:.17g}", hit->t) : "none");
                events.push_back(note);
            }
            return hit;
        };
    }
    return scene_->intersect(SceneRay{ray.origin, ray.direction}, recording);
}

template <class T>
void RayRecorder<T>::record_shadow(const Hit& hit, int level, BoundedRayLog& events) const {
    // Tracer::surface()'s shadow test.
    const RenderSettings& settings = tracer_.settings();
    if (settings.chessboard.shading == SurfaceShading::unlit) return;
    const Light& light = settings.light;
    if (light.type == LightType::none) return;
    const glm::dvec3 n = hit.normal;
    const glm::dvec3 origin = hit.position + tracer_.offset() * n;
    // As Tracer::surface(): with caustics the liquid blocks the shadow ray (the caustic map
    // brings the light that passes through it).
    const LiquidShadow liquid =
        tracer_.caustic_map() ? LiquidShadow::opaque : LiquidShadow::transparent;
    RayEvent shadow = event(RayEventKind::shadow, level);
    if (light.type == LightType::point) {
        const glm::dvec3 to_light = light.position - origin;
        const double cosine = glm::dot(n, to_light) / glm::length(to_light);
        shadow.direction = glm::normalize(to_light);
        shadow.visible =
            cosine > 0 && !scene_->occluded(SceneRay{origin, to_light, 0.0, 1.0}, 1.0, liquid);
    } else {
        const glm::dvec3 to_light = -light.direction;
        shadow.direction = to_light;
        shadow.visible = glm::dot(n, to_light) > 0 &&
                         !scene_->occluded(SceneRay{origin, to_light},
                                           std::numeric_limits<double>::infinity(), liquid);
    }
    events.push_back(shadow);
}

template <class T>
glm::dvec3 RayRecorder<T>::trace(const Ray& ray, int level, const glm::dvec3& throughput,
                                 std::optional<bool> in_liquid, BoundedRayLog& events) const {
    using Vec3 = glm::vec<3, T>;
    const RenderSettings& settings = tracer_.settings();
    const auto finish = [&](const glm::dvec3& out) {
        RayEvent e = event(RayEventKind::radiance, level);
        e.color = out;
        e.throughput = throughput;
        events.push_back(e);
        return out;
    };
    if (level > settings.tracer.max_depth) {
        events.push_back(event(RayEventKind::depth_limit, level));
        return finish(glm::dvec3(0.0));
    }
    Hit hit = intersect_recording(ray, level, events);
    if (hit.kind == HitKind::liquid) {
        RayEvent e = event(RayEventKind::liquid_hit, level);
        e.t = hit.t;
        e.position = hit.position;
        e.inside = hit.starts_inside;
        e.throughput = throughput;
        events.push_back(e);
        if (hit.starts_inside) {
            const Hit opaque = scene_->intersect(
                SceneRay{ray.origin, ray.direction, 0.0, hit.t + 2 * tracer_.offset()},
                LiquidIntersector{});
            if (opaque.hit()) {
                RayEvent c = event(RayEventKind::contact, level);
                c.t = opaque.t;
                c.detail = hit_kind_name(opaque.kind);
                events.push_back(c);
                hit = opaque;
            }
        }
    }

    // Beer-Lambert over this ray's segment, as Tracer::radiance applies it.
    const LiquidVolumeIntersector<T>* liquid = tracer_.liquid();
    const glm::dvec3& absorption = settings.liquid.absorption;
    std::optional<glm::dvec3> absorbed;
    if (liquid && absorption != glm::dvec3(0.0)) {
        const bool inside = hit.kind == HitKind::liquid
                                ? hit.starts_inside
                                : (in_liquid ? *in_liquid : liquid->contains(ray.origin));
        if (inside) {
            glm::dvec3 factor(1.0);
            if (!hit.hit()) factor = glm::dvec3(0.0);
            for (int c = 0; c < 3; ++c)
                if (hit.hit() && absorption[c] > 0) factor[c] = std::exp(-absorption[c] * hit.t);
            absorbed = factor;
        }
    }
    const auto record_absorbed = [&] {
        if (!absorbed) return;
        RayEvent e = event(RayEventKind::absorbed, level);
        e.t = hit.hit() ? hit.t : std::numeric_limits<double>::infinity();
        e.color = *absorbed;
        e.throughput = throughput;
        events.push_back(e);
    };

    if (hit.kind != HitKind::liquid) {
        // A leaf: its radiance (shading, shadows, sky or environment map, absorption) is the
        // tracer's own for this ray.
        RayEvent e;
        e.level = level;
        e.throughput = throughput;
        if (hit.kind == HitKind::none) {
            e.kind = RayEventKind::sky;
            e.direction = ray.direction;
        } else {
            e.kind = hit.kind == HitKind::floor ? RayEventKind::floor_hit : RayEventKind::box_hit;
            e.t = hit.t;
            e.position = hit.position;
            e.normal = hit.normal;
            if (hit.kind == HitKind::floor) {
                e.color = settings.chessboard.color_at(hit.position.x, hit.position.z);
            } else {
                e.box = hit.box_id;
                e.color = settings.boxes.at(std::size_t(hit.color_index)).color;
            }
        }
        RayCounts counts;
        const glm::dvec3 out = tracer_.radiance(ray, level, counts, in_liquid);
        if (hit.kind == HitKind::none) e.color = out;
        events.push_back(e);
        if (hit.hit()) record_shadow(hit, level, events);
        record_absorbed();
        return finish(out);
    }

    // Tracer::liquid_surface, step by step.
    const T ior = T(settings.liquid.ior);
    const bool inside = hit.starts_inside;
    const T n1 = inside ? ior : T(1), n2 = inside ? T(1) : ior;
    const Vec3 d(ray.direction);
    const Vec3 normal(hit.normal);
    const Vec3 facing = glm::dot(d, normal) < 0 ? normal : -normal;
    const T cosine = -glm::dot(d, facing);
    const Fresnel<T> fresnel = fresnel_dielectric(cosine, n1, n2);
    const glm::dvec3 facing_d(facing);
    {
        RayEvent e = event(RayEventKind::normal, level);
        e.normal = hit.normal;
        events.push_back(e);
        RayEvent f = event(RayEventKind::fresnel, level);
        f.cosine = double(cosine);
        f.n1 = double(n1);
        f.n2 = double(n2);
        f.reflectance = double(fresnel.reflectance);
        f.transmittance = double(fresnel.transmittance);
        events.push_back(f);
    }
    const glm::dvec3 carried = throughput * (absorbed ? *absorbed : glm::dvec3(1.0));
    glm::dvec3 out(0.0);
    if (fresnel.reflectance > 0) {
        const glm::dvec3 r(reflected_direction(d, facing));
        const Ray reflected{leave(hit.position, facing_d, r), r};
        RayEvent e = event(RayEventKind::reflected, level + 1);
        e.origin = reflected.origin;
        e.direction = reflected.direction;
        e.throughput = carried * double(fresnel.reflectance);
        events.push_back(e);
        out +=
            double(fresnel.reflectance) * trace(reflected, level + 1, e.throughput, inside, events);
    }
    std::optional<Vec3> t_dir;
    if (fresnel.transmittance > 0) t_dir = refracted_direction(d, facing, n1, n2);
    if (t_dir) {
        const glm::dvec3 td(*t_dir);
        const Ray refracted{leave(hit.position, -facing_d, td), td};
        RayEvent e = event(RayEventKind::refracted, level + 1);
        e.origin = refracted.origin;
        e.direction = refracted.direction;
        e.throughput = carried * double(fresnel.transmittance);
        events.push_back(e);
        out += double(fresnel.transmittance) *
               trace(refracted, level + 1, e.throughput, !inside, events);
    } else {
        RayEvent e = event(RayEventKind::total_internal_reflection, level);
        e.cosine = double(cosine);
        e.n1 = double(n1);
        e.n2 = double(n2);
        events.push_back(e);
    }
    if (absorbed) {
        for (int c = 0; c < 3; ++c)
            if (absorption[c] > 0) out[c] *= std::exp(-absorption[c] * hit.t);
        record_absorbed();
    }
    return finish(out);
}

template <class T>
RayRecording RayRecorder<T>::record_ray(const Ray& ray, int level) const {
    BoundedRayLog log(max_events_);
    RayEvent e = event(RayEventKind::camera_ray, level);
    e.origin = ray.origin;
    e.direction = ray.direction;
    log.push_back(e);
    RayRecording recording;
    recording.radiance = trace(ray, level, glm::dvec3(1.0), std::nullopt, log);
    recording.events = std::move(log.events());
    return recording;
}

template <class T>
RayRecording RayRecorder<T>::record(int px, int py, int sample) const {
    const Camera& camera = tracer_.camera();
    if (px < 0 || py < 0 || px >= camera.width() || py >= camera.height()) {
        throw std::out_of_range(fmt::format("pixel ({}, {}) is outside the {}x{} image", px, py,
                                            camera.width(), camera.height()));
    }
    if (sample < 0 || sample >= camera.samples_per_pixel()) {
        throw std::out_of_range(
            fmt::format("sample {} is outside 0 to {}", sample, camera.samples_per_pixel() - 1));
    }
    RayRecording recording = record_ray(camera.primary_ray(px, py, sample), 1);
    RayEvent& first = recording.events.front();
    first.pixel_x = px;
    first.pixel_y = py;
    first.sample = sample;
    return recording;
}

template class RayRecorder<float>;
template class RayRecorder<double>;

}  // namespace lbmtrace::render
