#include "reference/render/tracer.h"

#include "common/planner.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>

#include "common/timing.h"
#include "reference/render/analytic_surface.h"
#include "reference/render/optics.h"

namespace lbmtrace::render {

namespace {

constexpr double pi = std::numbers::pi;
/// Below this cosine between a new direction and the surface normal, origins move along the
/// normal instead of along the direction.
constexpr double min_offset_cosine = 0.01;

/// Bilinear lookup in a latitude-longitude map (render_settings.h, note 6): u wraps, v clamps.
glm::dvec3 lat_long(const Image& map, const glm::dvec3& direction) {
    const glm::dvec3 d = glm::normalize(direction);
    const double u = 0.5 + std::atan2(d.x, -d.z) / (2 * pi);
    const double v = std::acos(std::clamp(d.y, -1.0, 1.0)) / pi;
    const double x = u * map.width - 0.5, y = v * map.height - 0.5;
    const double fx = std::floor(x), fy = std::floor(y);
    const double ax = x - fx, ay = y - fy;
    const auto channel = [&](int px, int py, int c) {
        px = ((px % map.width) + map.width) % map.width;
        py = std::clamp(py, 0, map.height - 1);
        const int source = map.channels >= 3 ? c : 0;
        return double(map.pixels[map.index(px, py, source)]);
    };
    glm::dvec3 out(0.0);
    const int x0 = int(fx), y0 = int(fy);
    for (int c = 0; c < 3; ++c) {
        const double top = (1 - ax) * channel(x0, y0, c) + ax * channel(x0 + 1, y0, c);
        const double bottom = (1 - ax) * channel(x0, y0 + 1, c) + ax * channel(x0 + 1, y0 + 1, c);
        out[c] = (1 - ay) * top + ay * bottom;
    }
    return out;
}

/// The floor beyond the board (tracer.h, "Floor"): the scene's answer `hit` for `ray`, or the
/// plane y = board.origin.y where that is nearer. On the board the scene's own floor hit has the
/// same t (recomputed from the plane in double), so its answer stands; and a liquid hit there is
/// left to the scene, which decides between the liquid resting on the board and the board's
/// quad (the contact rule then hands over to the floor). Beyond the board the plane is nearer
/// than whatever the scene found behind it.
Hit with_floor_plane(const SceneRay& ray, const Hit& hit, const Chessboard& board) {
    const double height = board.origin.y;
    const double d = ray.direction.y;
    if (d == 0.0) return hit;
    const double t = (height - ray.origin.y) / d;
    if (!(t >= ray.t_min && t <= ray.t_max && t < hit.t)) return hit;
    Hit plane;
    plane.kind = HitKind::floor;
    plane.t = t;
    plane.position = ray.at(t);
    plane.position.y = height;
    plane.normal = glm::dvec3(0.0, d > 0.0 ? -1.0 : 1.0, 0.0);
    const bool on_board =
        plane.position.x >= board.origin.x && plane.position.x <= board.origin.x + board.extent.x &&
        plane.position.z >= board.origin.z && plane.position.z <= board.origin.z + board.extent.y;
    if (hit.kind == HitKind::liquid && on_board) return hit;
    return plane;
}

/// Whether the plane y = height crosses the ray over [ray.t_min, t_stop] (shadow rays).
bool floor_plane_blocks(const SceneRay& ray, double t_stop, double height) {
    const double d = ray.direction.y;
    if (d == 0.0) return false;
    const double t = (height - ray.origin.y) / d;
    return t >= ray.t_min && t <= std::min(t_stop, ray.t_max);
}

RayEvent event(RayEventKind kind, int level) {
    RayEvent e;
    e.kind = kind;
    e.level = level;
    return e;
}

}  // namespace

template <class T>
Tracer<T>::Tracer(const RenderSettings& settings, std::optional<Volume<T>> volume)
    : settings_(settings),
      camera_(settings.camera),
      offset_(tracer_offset_cells * settings.volume.cell_size) {
    SceneGeometry geometry = scene_geometry(settings_);
    device_ = std::make_unique<EmbreeDevice>();
    const TracerSettings& tracer = settings_.tracer;
    surface_stats_.method = tracer.method;
    LiquidIntersector callback;
    if (volume) {
        Stopwatch exact;
        // The min/max grid only for the exact DDA (or --full-pipeline): cast and mesh never
        // walk it.
        const RenderPlan plan = plan_render(settings_, true, settings_.full_pipeline);
        liquid_ = std::make_unique<LiquidVolumeIntersector<T>>(
            std::move(*volume), settings_.volume, T(tracer.iso), tracer.normals, plan.min_max_grid);
        surface_stats_.exact_seconds = exact.seconds();
        switch (tracer.method) {
            case SurfaceMethod::trace:
                surface_ = liquid_.get();
                break;
            case SurfaceMethod::cast: {
                CastSettings<T> cast;
                cast.step = T(tracer.cast_step);
                cast.bisection_steps = tracer.cast_bisection;
                method_surface_ = std::make_unique<CastSurface<T>>(*liquid_, cast);
                surface_ = method_surface_.get();
                break;
            }
            case SurfaceMethod::mesh: {
                auto mesh = std::make_unique<MeshSurface<T>>(*liquid_, *device_, tracer.mesh_refine,
                                                             tracer.normals);
                surface_stats_.mesh = mesh->stats();
                method_surface_ = std::move(mesh);
                surface_ = method_surface_.get();
                break;
            }
            case SurfaceMethod::analytic:
                method_surface_ =
                    std::make_unique<AnalyticSurface>(settings_.liquid_shapes, settings_.gas_shapes,
                                                      settings_.obstacle_shapes, settings_.volume);
                surface_ = method_surface_.get();
                break;
            case SurfaceMethod::viewspace:
                // The GL port's approximation: the CLI refuses it elsewhere (check_viewspace).
                throw std::invalid_argument(
                    "Tracer: the viewspace method is the GL port's only; the reference has none");
        }
        callback = surface_->callback();
        if (!geometry.liquid_box) {
            geometry.liquid_box = std::pair{settings_.volume.box_min(), settings_.volume.box_max()};
        }
    } else {
        geometry.liquid_box.reset();
    }
    scene_ = std::make_unique<EmbreeScene>(*device_, geometry, std::move(callback));
    if (settings_.sky.with_environment_map())
        environment_ = read_image(settings_.sky.environment_map);
    const RenderPlan plan = plan_render(settings_, surface_ != nullptr, settings_.full_pipeline);
    full_pipeline_ = settings_.full_pipeline;
    shade_caustics_ = plan.caustics;
    if (plan.photon_map) caustics_ = build_photon_map<T>(settings_, *surface_, &photon_stats_);
}

template <class T>
Tracer<T>::~Tracer() = default;

template <class T>
glm::dvec3 Tracer<T>::sky(const glm::dvec3& direction) const {
    if (environment_) return lat_long(*environment_, direction);
    return settings_.sky.color;
}

template <class T>
glm::dvec3 Tracer<T>::leave(const glm::dvec3& point, const glm::dvec3& side_normal,
                            const glm::dvec3& direction) const {
    const double cosine = glm::dot(direction, side_normal);
    if (cosine >= min_offset_cosine) return point + (offset_ / cosine) * direction;
    return point + offset_ * side_normal;
}

template <class T>
template <class Events>
glm::dvec3 Tracer<T>::direct_irradiance(const Hit& hit, LiquidShadow liquid, int level,
                                        RayCounts& counts, Events& events) const {
    const Light& light = settings_.light;
    const glm::dvec3 n = hit.normal;  // faces against the ray
    const glm::dvec3 origin = hit.position + offset_ * n;
    const auto shadow = [&](const glm::dvec3& direction, bool visible) {
        RayEvent e = event(RayEventKind::shadow, level);
        e.direction = direction;
        e.visible = visible;
        events.push_back(std::move(e));
    };
    if (light.type == LightType::point) {
        const glm::dvec3 to_light = light.position - origin;
        const double distance2 = glm::dot(to_light, to_light);
        const double cosine = glm::dot(n, to_light) / std::sqrt(distance2);
        if (!(cosine > 0)) {
            if constexpr (Events::enabled) shadow(glm::normalize(to_light), false);
            return glm::dvec3(0.0);
        }
        ++counts.shadow;
        const SceneRay ray{origin, to_light, 0.0, 1.0};
        const bool blocked = floor_plane_blocks(ray, 1.0, settings_.chessboard.origin.y) ||
                             scene_->occluded(ray, 1.0, liquid);
        if constexpr (Events::enabled) shadow(glm::normalize(to_light), !blocked);
        if (blocked) return glm::dvec3(0.0);
        return light.color * (light.intensity * cosine / distance2);
    }
    const glm::dvec3 to_light = -light.direction;
    const double cosine = glm::dot(n, to_light);
    if (!(cosine > 0)) {
        if constexpr (Events::enabled) shadow(to_light, false);
        return glm::dvec3(0.0);
    }
    ++counts.shadow;
    const SceneRay ray{origin, to_light};
    const double t_stop = std::numeric_limits<double>::infinity();
    const bool blocked = floor_plane_blocks(ray, t_stop, settings_.chessboard.origin.y) ||
                         scene_->occluded(ray, t_stop, liquid);
    if constexpr (Events::enabled) shadow(to_light, !blocked);
    if (blocked) return glm::dvec3(0.0);
    return light.color * (light.intensity * cosine);
}

template <class T>
template <class Events>
glm::dvec3 Tracer<T>::surface(const Hit& hit, const glm::dvec3& color, int level, RayCounts& counts,
                              Events& events) const {
    if (settings_.chessboard.shading == SurfaceShading::unlit) {
        // --full-pipeline traces the shadow rays the unlit surface ignores.
        if (full_pipeline_ && settings_.light.type != LightType::none)
            (void)direct_irradiance(hit, LiquidShadow::transparent, level, counts, events);
        return color;
    }
    if (settings_.light.type == LightType::none) return glm::dvec3(0.0);
    if (!shade_caustics_) {
        return color / pi *
               direct_irradiance(hit, LiquidShadow::transparent, level, counts, events);
    }
    // With caustics the shadow ray stops at the liquid and the floor adds the caustic map's
    // irradiance instead (tracer.h, "Caustics"). Photons land on the floor's upper side; a floor
    // seen from below gets none.
    glm::dvec3 irradiance = direct_irradiance(hit, LiquidShadow::opaque, level, counts, events);
    if (hit.kind == HitKind::floor && hit.normal.y > 0)
        irradiance += caustics_->irradiance(hit.position.x, hit.position.z);
    return color / pi * irradiance;
}

template <class T>
template <class Events>
glm::dvec3 Tracer<T>::liquid_surface(const Ray& ray, const Hit& hit, int level,
                                     const glm::dvec3& throughput, RayCounts& counts,
                                     Events& events) const {
    using Vec3 = glm::vec<3, T>;
    const T ior = T(settings_.liquid.ior);
    const bool inside = hit.starts_inside;
    const T n1 = inside ? ior : T(1), n2 = inside ? T(1) : ior;
    const Vec3 d(ray.direction);
    const Vec3 normal(hit.normal);
    const Vec3 facing = glm::dot(d, normal) < 0 ? normal : -normal;  // against the ray
    const T cosine = -glm::dot(d, facing);
    const Fresnel<T> fresnel = fresnel_dielectric(cosine, n1, n2);
    const glm::dvec3 facing_d(facing);
    if constexpr (Events::enabled) {
        RayEvent e = event(RayEventKind::normal, level);
        e.normal = hit.normal;
        events.push_back(std::move(e));
        RayEvent f = event(RayEventKind::fresnel, level);
        f.cosine = double(cosine);
        f.n1 = double(n1);
        f.n2 = double(n2);
        f.reflectance = double(fresnel.reflectance);
        f.transmittance = double(fresnel.transmittance);
        events.push_back(std::move(f));
    }
    // A spawned ray's event, before its subtree.
    const auto spawned = [&](RayEventKind kind, const Ray& child, const glm::dvec3& carried) {
        RayEvent e = event(kind, level + 1);
        e.origin = child.origin;
        e.direction = child.direction;
        e.throughput = carried;
        events.push_back(std::move(e));
    };
    glm::dvec3 out(0.0);
    if (fresnel.reflectance > 0) {
        const glm::dvec3 r(reflected_direction(d, facing));
        const Ray reflected{leave(hit.position, facing_d, r), r};
        const glm::dvec3 carried = throughput * double(fresnel.reflectance);
        if constexpr (Events::enabled) spawned(RayEventKind::reflected, reflected, carried);
        out += double(fresnel.reflectance) *
               trace(reflected, level + 1, carried, inside, counts, events);
    }
    std::optional<Vec3> t;
    if (fresnel.transmittance > 0) t = refracted_direction(d, facing, n1, n2);
    if (t) {
        const glm::dvec3 td(*t);
        const Ray refracted{leave(hit.position, -facing_d, td), td};
        const glm::dvec3 carried = throughput * double(fresnel.transmittance);
        if constexpr (Events::enabled) spawned(RayEventKind::refracted, refracted, carried);
        out += double(fresnel.transmittance) *
               trace(refracted, level + 1, carried, !inside, counts, events);
    } else if constexpr (Events::enabled) {
        RayEvent e = event(RayEventKind::total_internal_reflection, level);
        e.cosine = double(cosine);
        e.n1 = double(n1);
        e.n2 = double(n2);
        events.push_back(std::move(e));
    }
    return out;
}

template <class T>
Hit Tracer<T>::first_hit(const Ray& ray) const {
    const SceneRay scene_ray{ray.origin, ray.direction};
    return with_floor_plane(scene_ray, scene_->intersect(scene_ray), settings_.chessboard);
}

template <class T>
template <class Events>
Hit Tracer<T>::intersect(const Ray& ray, int level, Events& events) const {
    if constexpr (Events::enabled) {
        // The exact tracer's own intersector, for this query with the sink (the scene's
        // callback is the same intersector without one). Cast and mesh walk no dual cells.
        if (liquid_ && surface_ == liquid_.get()) {
            LevelledEvents<Events> walk{events, level};
            const LiquidIntersector recording = [&](const glm::dvec3& origin,
                                                    const glm::dvec3& direction, double t_near,
                                                    double t_far) {
                return liquid_->intersect(origin, direction, t_near, t_far, walk);
            };
            const SceneRay scene_ray{ray.origin, ray.direction};
            return with_floor_plane(scene_ray, scene_->intersect(scene_ray, recording),
                                    settings_.chessboard);
        }
    }
    return first_hit(ray);
}

template <class T>
glm::dvec3 Tracer<T>::radiance(const Ray& ray, int level, RayCounts& counts,
                               std::optional<bool> in_liquid) const {
    NoRayEvents none;
    return trace(ray, level, glm::dvec3(1.0), in_liquid, counts, none);
}

template <class T>
template <class Events>
glm::dvec3 Tracer<T>::trace(const Ray& ray, int level, const glm::dvec3& throughput,
                            std::optional<bool> in_liquid, RayCounts& counts,
                            Events& events) const {
    // The ray's radiance, told to the sink when its subtree is done.
    const auto finish = [&](const glm::dvec3& out) {
        if constexpr (Events::enabled) {
            RayEvent e = event(RayEventKind::radiance, level);
            e.color = out;
            e.throughput = throughput;
            events.push_back(std::move(e));
        }
        return out;
    };
    if (level > settings_.tracer.max_depth) {
        if constexpr (Events::enabled) events.push_back(event(RayEventKind::depth_limit, level));
        return finish(glm::dvec3(0.0));
    }
    ++(level == 1 ? counts.camera : counts.secondary);
    Hit hit = intersect(ray, level, events);
    if constexpr (Events::enabled) {
        if (hit.kind == HitKind::liquid) {
            RayEvent e = event(RayEventKind::liquid_hit, level);
            e.t = hit.t;
            e.position = hit.position;
            e.inside = hit.starts_inside;
            e.throughput = throughput;
            events.push_back(std::move(e));
        }
    }
    if (hit.kind == HitKind::liquid && hit.starts_inside) {
        // Contact (tracer.h): an opaque surface just past the exit is what the ray meets.
        ++counts.contact;
        const SceneRay near_exit{ray.origin, ray.direction, 0.0, hit.t + 2 * offset_};
        const Hit opaque = with_floor_plane(
            near_exit, scene_->intersect(near_exit, LiquidIntersector{}), settings_.chessboard);
        if (opaque.hit()) {
            if constexpr (Events::enabled) {
                RayEvent e = event(RayEventKind::contact, level);
                e.t = opaque.t;
                e.detail = hit_kind_name(opaque.kind);
                events.push_back(std::move(e));
            }
            hit = opaque;
        }
    }

    // Beer-Lambert over this ray's segment when it travels in the liquid ("Absorption").
    const glm::dvec3& absorption = settings_.liquid.absorption;
    bool absorbing = false;
    if (liquid_ && (absorption != glm::dvec3(0.0) || full_pipeline_)) {
        absorbing = hit.kind == HitKind::liquid
                        ? hit.starts_inside
                        : (in_liquid ? *in_liquid : surface_->contains(ray.origin));
    }
    // What reaches the camera of the light the segment carries (events only).
    glm::dvec3 absorbed(1.0), carried = throughput;
    if constexpr (Events::enabled) {
        if (absorbing) {
            for (int c = 0; c < 3; ++c) {
                if (!hit.hit()) {
                    absorbed[c] = 0.0;
                } else if (absorption[c] > 0) {
                    absorbed[c] = std::exp(-absorption[c] * hit.t);
                }
            }
            carried = throughput * absorbed;
        }
    }
    const auto leaf = [&](RayEventKind kind, const glm::dvec3& color) {
        RayEvent e = event(kind, level);
        e.throughput = throughput;
        e.color = color;
        if (kind == RayEventKind::sky) {
            e.direction = ray.direction;
        } else {
            e.t = hit.t;
            e.position = hit.position;
            e.normal = hit.normal;
            if (hit.kind == HitKind::box) e.box = hit.box_id;
        }
        events.push_back(std::move(e));
    };

    glm::dvec3 out(0.0);
    switch (hit.kind) {
        case HitKind::none:
            out = sky(ray.direction);
            if constexpr (Events::enabled) leaf(RayEventKind::sky, out);
            break;
        case HitKind::floor: {
            const glm::dvec3 color = settings_.chessboard.color_at(hit.position.x, hit.position.z);
            if constexpr (Events::enabled) leaf(RayEventKind::floor_hit, color);
            out = surface(hit, color, level, counts, events);
            break;
        }
        case HitKind::box: {
            const glm::dvec3& color = settings_.boxes.at(std::size_t(hit.color_index)).color;
            if constexpr (Events::enabled) leaf(RayEventKind::box_hit, color);
            out = surface(hit, color, level, counts, events);
            break;
        }
        case HitKind::liquid:
            out = liquid_surface(ray, hit, level, carried, counts, events);
            break;
    }
    if (absorbing) {
        if constexpr (Events::enabled) {
            RayEvent e = event(RayEventKind::absorbed, level);
            e.t = hit.hit() ? hit.t : std::numeric_limits<double>::infinity();
            e.color = absorbed;
            e.throughput = throughput;
            events.push_back(std::move(e));
        }
        // A ray inside never escapes (the liquid is closed), but guard inf * 0 anyway. Without
        // absorption (--full-pipeline's pass) nothing is absorbed, not even over an infinite
        // path: a mesh or cast surface may disagree with the interpolant's inside.
        if (!hit.hit() && absorption != glm::dvec3(0.0)) return finish(glm::dvec3(0.0));
        for (int c = 0; c < 3; ++c) {
            if (absorption[c] > 0) out[c] *= std::exp(-absorption[c] * hit.t);
        }
    }
    return finish(out);
}

template <class T>
RayRecording Tracer<T>::record_ray(const Ray& ray, int level, std::size_t max_events) const {
    BoundedRayLog log(max_events);
    RayEvent first = event(RayEventKind::camera_ray, level);
    first.origin = ray.origin;
    first.direction = ray.direction;
    log.push_back(std::move(first));
    RayCounts counts;
    RayRecording recording;
    recording.radiance = trace(ray, level, glm::dvec3(1.0), std::nullopt, counts, log);
    recording.events = std::move(log.events());
    return recording;
}

template <class T>
RayRecording Tracer<T>::record(int px, int py, int sample, std::size_t max_events) const {
    if (px < 0 || py < 0 || px >= camera_.width() || py >= camera_.height()) {
        throw std::out_of_range(fmt::format("pixel ({}, {}) is outside the {}x{} image", px, py,
                                            camera_.width(), camera_.height()));
    }
    if (sample < 0 || sample >= camera_.samples_per_pixel()) {
        throw std::out_of_range(
            fmt::format("sample {} is outside 0 to {}", sample, camera_.samples_per_pixel() - 1));
    }
    RayRecording recording = record_ray(camera_.primary_ray(px, py, sample), 1, max_events);
    RayEvent& first = recording.events.front();
    first.pixel_x = px;
    first.pixel_y = py;
    first.sample = sample;
    return recording;
}

template <class T>
glm::dvec3 Tracer<T>::pixel(int px, int py, RayCounts& counts) const {
    const int spp = camera_.samples_per_pixel();
    glm::dvec3 sum(0.0);
    for (int s = 0; s < spp; ++s) sum += radiance(camera_.primary_ray(px, py, s), 1, counts);
    return sum / double(spp);
}

template <class T>
Image Tracer<T>::render(RenderStats* stats) const {
    Stopwatch watch;
    Image image;
    image.width = camera_.width();
    image.height = camera_.height();
    image.channels = 3;
    image.pixels.assign(std::size_t(image.width) * image.height * 3, 0.0f);
    const int tiles_x = (image.width + tracer_tile_size - 1) / tracer_tile_size;
    const int tiles_y = (image.height + tracer_tile_size - 1) / tracer_tile_size;
    std::atomic<std::int64_t> camera_rays{0}, secondary_rays{0}, shadow_rays{0}, contact_rays{0};
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const auto& range) {
        RayCounts counts;
        for (int tile = range.begin(); tile != range.end(); ++tile) {
            const int x0 = (tile % tiles_x) * tracer_tile_size;
            const int y0 = (tile / tiles_x) * tracer_tile_size;
            const int x1 = std::min(x0 + tracer_tile_size, image.width);
            const int y1 = std::min(y0 + tracer_tile_size, image.height);
            for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < x1; ++x) {
                    const glm::dvec3 value = pixel(x, y, counts);
                    for (int c = 0; c < 3; ++c)
                        image.pixels[image.index(x, y, c)] = float(value[c]);
                }
            }
        }
        camera_rays += counts.camera;
        secondary_rays += counts.secondary;
        shadow_rays += counts.shadow;
        contact_rays += counts.contact;
    });
    if (stats) {
        stats->rays = RayCounts{camera_rays.load(), secondary_rays.load(), shadow_rays.load(),
                                contact_rays.load()};
        stats->seconds = watch.seconds();
        stats->caustics = shade_caustics_;
        stats->photons = photon_stats_;
    }
    return image;
}

template class Tracer<float>;
template class Tracer<double>;

}  // namespace lbmtrace::render
