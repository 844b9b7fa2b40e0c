#include "reference/render/tracer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>

#include "common/timing.h"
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
        liquid_ = std::make_unique<LiquidVolumeIntersector<T>>(std::move(*volume), settings_.volume,
                                                               T(tracer.iso), tracer.normals);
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
    if (surface_ && settings_.with_caustics())
        caustics_ = build_photon_map<T>(settings_, *surface_, &photon_stats_);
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
glm::dvec3 Tracer<T>::direct_irradiance(const Hit& hit, LiquidShadow liquid,
                                        RayCounts& counts) const {
    const Light& light = settings_.light;
    const glm::dvec3 n = hit.normal;  // faces against the ray
    const glm::dvec3 origin = hit.position + offset_ * n;
    if (light.type == LightType::point) {
        const glm::dvec3 to_light = light.position - origin;
        const double distance2 = glm::dot(to_light, to_light);
        const double cosine = glm::dot(n, to_light) / std::sqrt(distance2);
        if (!(cosine > 0)) return glm::dvec3(0.0);
        ++counts.shadow;
        if (scene_->occluded(SceneRay{origin, to_light, 0.0, 1.0}, 1.0, liquid))
            return glm::dvec3(0.0);
        return light.color * (light.intensity * cosine / distance2);
    }
    const glm::dvec3 to_light = -light.direction;
    const double cosine = glm::dot(n, to_light);
    if (!(cosine > 0)) return glm::dvec3(0.0);
    ++counts.shadow;
    if (scene_->occluded(SceneRay{origin, to_light}, std::numeric_limits<double>::infinity(),
                         liquid))
        return glm::dvec3(0.0);
    return light.color * (light.intensity * cosine);
}

template <class T>
glm::dvec3 Tracer<T>::surface(const Hit& hit, const glm::dvec3& color, RayCounts& counts) const {
    if (settings_.chessboard.shading == SurfaceShading::unlit) return color;
    if (settings_.light.type == LightType::none) return glm::dvec3(0.0);
    if (!caustics_) return color / pi * direct_irradiance(hit, LiquidShadow::transparent, counts);
    // With caustics the shadow ray stops at the liquid and the floor adds the caustic map's
    // irradiance instead (tracer.h, "Caustics"). Photons land on the floor's upper side; a floor
    // seen from below gets none.
    glm::dvec3 irradiance = direct_irradiance(hit, LiquidShadow::opaque, counts);
    if (hit.kind == HitKind::floor && hit.normal.y > 0)
        irradiance += caustics_->irradiance(hit.position.x, hit.position.z);
    return color / pi * irradiance;
}

template <class T>
glm::dvec3 Tracer<T>::liquid_surface(const Ray& ray, const Hit& hit, int level,
                                     RayCounts& counts) const {
    using Vec3 = glm::vec<3, T>;
    const T ior = T(settings_.liquid.ior);
    const bool inside = hit.starts_inside;
    const T n1 = inside ? ior : T(1), n2 = inside ? T(1) : ior;
    const Vec3 d(ray.direction);
    const Vec3 normal(hit.normal);
    const Vec3 facing = glm::dot(d, normal) < 0 ? normal : -normal;  // against the ray
    const Fresnel<T> fresnel = fresnel_dielectric(-glm::dot(d, facing), n1, n2);
    const glm::dvec3 facing_d(facing);
    glm::dvec3 out(0.0);
    if (fresnel.reflectance > 0) {
        const glm::dvec3 r(reflected_direction(d, facing));
        const Ray reflected{leave(hit.position, facing_d, r), r};
        out += double(fresnel.reflectance) * radiance(reflected, level + 1, counts, inside);
    }
    if (fresnel.transmittance > 0) {
        if (const std::optional<Vec3> t = refracted_direction(d, facing, n1, n2)) {
            const glm::dvec3 td(*t);
            const Ray refracted{leave(hit.position, -facing_d, td), td};
            out += double(fresnel.transmittance) * radiance(refracted, level + 1, counts, !inside);
        }
    }
    return out;
}

template <class T>
Hit Tracer<T>::first_hit(const Ray& ray) const {
    return scene_->intersect(SceneRay{ray.origin, ray.direction});
}

template <class T>
glm::dvec3 Tracer<T>::radiance(const Ray& ray, int level, RayCounts& counts,
                               std::optional<bool> in_liquid) const {
    if (level > settings_.tracer.max_depth) return glm::dvec3(0.0);
    ++(level == 1 ? counts.camera : counts.secondary);
    Hit hit = first_hit(ray);
    if (hit.kind == HitKind::liquid && hit.starts_inside) {
        // Contact (tracer.h): an opaque surface just past the exit is what the ray meets.
        ++counts.contact;
        const Hit opaque = scene_->intersect(
            SceneRay{ray.origin, ray.direction, 0.0, hit.t + 2 * offset_}, LiquidIntersector{});
        if (opaque.hit()) hit = opaque;
    }
    glm::dvec3 out(0.0);
    switch (hit.kind) {
        case HitKind::none:
            out = sky(ray.direction);
            break;
        case HitKind::floor:
            out =
                surface(hit, settings_.chessboard.color_at(hit.position.x, hit.position.z), counts);
            break;
        case HitKind::box:
            out = surface(hit, settings_.boxes.at(std::size_t(hit.color_index)).color, counts);
            break;
        case HitKind::liquid:
            out = liquid_surface(ray, hit, level, counts);
            break;
    }
    const glm::dvec3& absorption = settings_.liquid.absorption;
    if (liquid_ && absorption != glm::dvec3(0.0)) {
        const bool inside = hit.kind == HitKind::liquid
                                ? hit.starts_inside
                                : (in_liquid ? *in_liquid : surface_->contains(ray.origin));
        if (inside) {
            // A ray inside never escapes (the liquid is closed), but guard inf * 0 anyway.
            if (!hit.hit()) return glm::dvec3(0.0);
            for (int c = 0; c < 3; ++c) {
                if (absorption[c] > 0) out[c] *= std::exp(-absorption[c] * hit.t);
            }
        }
    }
    return out;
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
        stats->caustics = caustics_.has_value();
        stats->photons = photon_stats_;
    }
    return image;
}

template class Tracer<float>;
template class Tracer<double>;

}  // namespace lbmtrace::render
