#include "reference/render/photon_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "common/timing.h"
#include "reference/render/embree_adapter.h"
#include "reference/render/optics.h"
#include "reference/render/tracer.h"

namespace lbmtrace::render {

namespace {

constexpr double pi = std::numbers::pi;
/// As the tracer's: below this cosine origins move along the normal.
constexpr double min_offset_cosine = 0.01;
/// Blocks whose floor hits are held at once before they are splatted.
constexpr std::int64_t blocks_per_wave = 256;

/// splitmix64 over a counter seeded with the photon's index alone.
class PhotonRng {
  public:
    explicit PhotonRng(std::uint64_t photon) : state_(photon * 0xD1B54A32D192ED03ull) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1).
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }

  private:
    std::uint64_t state_;
};

/// An orthonormal pair perpendicular to unit w.
void basis(const glm::dvec3& w, glm::dvec3& u, glm::dvec3& v) {
    const glm::dvec3 a = std::abs(w.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    u = glm::normalize(glm::cross(a, w));
    v = glm::cross(w, u);
}

/// Whether the ray o + t d (t >= 0) meets the box [lo, hi].
bool ray_meets_box(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo,
                   const glm::dvec3& hi) {
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return false;
            continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

struct Emitted {
    glm::dvec3 origin{0.0};
    glm::dvec3 direction{0.0};
};

/// How photons leave the light.
class Emitter {
  public:
    explicit Emitter(const RenderSettings& settings) : light_(settings.light) {
        lo_ = settings.volume.box_min();
        hi_ = settings.volume.box_max();
        const glm::dvec3 centre = 0.5 * (lo_ + hi_);
        const double n = double(settings.caustics.photons);
        if (light_.type == LightType::point) {
            axis_ = centre - light_.position;
            const double distance = glm::length(axis_);
            const double radius = 0.5 * glm::length(hi_ - lo_);
            if (distance <= radius || distance == 0.0) {
                axis_ = glm::dvec3(0, -1, 0);
                cos_max_ = -1.0;
            } else {
                axis_ /= distance;
                const double s = radius / distance;
                cos_max_ = std::sqrt(std::max(0.0, 1.0 - s * s));
            }
            basis(axis_, u_, v_);
            power_ = light_.color * (light_.intensity * 2 * pi * (1 - cos_max_) / n);
        } else {
            axis_ = glm::normalize(light_.direction);
            basis(axis_, u_, v_);
            double s_min = std::numeric_limits<double>::infinity();
            a_min_ = b_min_ = s_min;
            double a_max = -s_min, b_max = -s_min;
            for (int c = 0; c < 8; ++c) {
                const glm::dvec3 p((c & 1) ? hi_.x : lo_.x, (c & 2) ? hi_.y : lo_.y,
                                   (c & 4) ? hi_.z : lo_.z);
                const double s = glm::dot(p, axis_), a = glm::dot(p, u_), b = glm::dot(p, v_);
                s_min = std::min(s_min, s);
                a_min_ = std::min(a_min_, a);
                b_min_ = std::min(b_min_, b);
                a_max = std::max(a_max, a);
                b_max = std::max(b_max, b);
            }
            a_size_ = a_max - a_min_;
            b_size_ = b_max - b_min_;
            s_start_ = s_min - settings.volume.cell_size;
            power_ = light_.color * (light_.intensity * a_size_ * b_size_ / n);
        }
    }

    Emitted emit(PhotonRng& rng) const {
        const double r1 = rng.uniform(), r2 = rng.uniform();
        if (light_.type == LightType::point) {
            const double cosine = 1.0 - r1 * (1.0 - cos_max_);
            const double sine = std::sqrt(std::max(0.0, 1.0 - cosine * cosine));
            const double phi = 2 * pi * r2;
            const glm::dvec3 d =
                glm::normalize(cosine * axis_ + sine * (std::cos(phi) * u_ + std::sin(phi) * v_));
            return {light_.position, d};
        }
        const double a = a_min_ + r1 * a_size_, b = b_min_ + r2 * b_size_;
        return {a * u_ + b * v_ + s_start_ * axis_, axis_};
    }

    bool meets_box(const Emitted& e) const {
        return ray_meets_box(e.origin, e.direction, lo_, hi_);
    }
    /// Every photon's power.
    const glm::dvec3& power() const { return power_; }

  private:
    Light light_;
    glm::dvec3 lo_, hi_;
    glm::dvec3 axis_{0.0}, u_{0.0}, v_{0.0};
    double cos_max_ = 1.0;
    double a_min_ = 0, b_min_ = 0, a_size_ = 0, b_size_ = 0, s_start_ = 0;
    glm::dvec3 power_{0.0};
};

struct Deposit {
    double x = 0, z = 0;
    glm::dvec3 power{0.0};
};

/// The photon tracer's event sinks: none for the map, a PhotonRecord for record_photons.
struct NoPhotonEvents {
    void liquid_hit(const glm::dvec3&) {}
};
struct PhotonRecorder {
    PhotonRecord& record;
    void liquid_hit(const glm::dvec3& position) {
        if (record.liquid_hits++ == 0) record.first_liquid_hit = position;
    }
};

struct BlockResult {
    std::vector<Deposit> deposits;
    std::int64_t through_box = 0;
    glm::dvec3 box_power{0.0};
};

template <class T>
class PhotonTracer {
  public:
    using Vec3 = glm::vec<3, T>;

    PhotonTracer(const RenderSettings& settings, const LiquidSurface& liquid,
                 const EmbreeScene& scene)
        : settings_(settings),
          liquid_(liquid),
          scene_(scene),
          offset_(tracer_offset_cells * settings.volume.cell_size) {}

    /// Follows one photon; the floor hit it leaves, if any. `events` hears of every liquid
    /// surface it meets (NoPhotonEvents: nothing, compiled away; PhotonRecorder: a record).
    template <class Events>
    std::optional<Deposit> trace(glm::dvec3 origin, glm::dvec3 direction, glm::dvec3 power,
                                 PhotonRng& rng, Events& events) const {
        const glm::dvec3& absorption = settings_.liquid.absorption;
        const T ior = T(settings_.liquid.ior);
        bool specular = false;
        std::optional<bool> in_liquid;  // from the path once it has met the liquid (tracer.h)
        for (int level = 1; level <= settings_.tracer.max_depth; ++level) {
            Hit hit = scene_.intersect(SceneRay{origin, direction});
            if (hit.kind == HitKind::liquid && hit.starts_inside) {
                const Hit opaque = scene_.intersect(
                    SceneRay{origin, direction, 0.0, hit.t + 2 * offset_}, LiquidIntersector{});
                if (opaque.hit()) hit = opaque;
            }
            if (!hit.hit()) return std::nullopt;
            if (absorption != glm::dvec3(0.0)) {
                const bool inside = hit.kind == HitKind::liquid
                                        ? hit.starts_inside
                                        : (in_liquid ? *in_liquid : liquid_.contains(origin));
                if (inside) {
                    for (int c = 0; c < 3; ++c) {
                        if (absorption[c] > 0) power[c] *= std::exp(-absorption[c] * hit.t);
                    }
                }
            }
            if (hit.kind == HitKind::floor) {
                if (!specular) return std::nullopt;
                return Deposit{hit.position.x, hit.position.z, power};
            }
            if (hit.kind != HitKind::liquid) return std::nullopt;  // a box absorbs it
            events.liquid_hit(hit.position);
            const bool inside = hit.starts_inside;
            const T n1 = inside ? ior : T(1), n2 = inside ? T(1) : ior;
            const Vec3 d(direction);
            const Vec3 normal(hit.normal);
            const Vec3 facing = glm::dot(d, normal) < 0 ? normal : -normal;
            const Fresnel<T> fresnel = fresnel_dielectric(-glm::dot(d, facing), n1, n2);
            const glm::dvec3 facing_d(facing);
            specular = true;
            std::optional<Vec3> refracted;
            if (rng.uniform() >= double(fresnel.reflectance))
                refracted = refracted_direction(d, facing, n1, n2);
            in_liquid = refracted ? !inside : inside;
            if (refracted) {
                direction = glm::dvec3(*refracted);
                origin = leave(hit.position, -facing_d, direction);
            } else {
                direction = glm::dvec3(reflected_direction(d, facing));
                origin = leave(hit.position, facing_d, direction);
            }
        }
        return std::nullopt;
    }

  private:
    glm::dvec3 leave(const glm::dvec3& point, const glm::dvec3& side_normal,
                     const glm::dvec3& direction) const {
        const double cosine = glm::dot(direction, side_normal);
        if (cosine >= min_offset_cosine) return point + (offset_ / cosine) * direction;
        return point + offset_ * side_normal;
    }

    const RenderSettings& settings_;
    const LiquidSurface& liquid_;
    const EmbreeScene& scene_;
    double offset_;
};

/// The scene of settings' floor and boxes with the liquid's box, and the emitter and tracer
/// over it: what following photons needs, for the map and for record_photons alike.
template <class T>
struct PhotonSetup {
    PhotonSetup(const RenderSettings& settings, const LiquidSurface& liquid)
        : scene(device, geometry(settings), liquid.callback()),
          emitter(settings),
          tracer(settings, liquid, scene) {}
    PhotonSetup(const PhotonSetup&) = delete;
    PhotonSetup& operator=(const PhotonSetup&) = delete;

    static SceneGeometry geometry(const RenderSettings& settings) {
        SceneGeometry g = scene_geometry(settings);
        g.liquid_box = std::pair{settings.volume.box_min(), settings.volume.box_max()};
        return g;
    }

    const EmbreeDevice device;
    const EmbreeScene scene;
    const Emitter emitter;
    const PhotonTracer<T> tracer;
};

}  // namespace

void splat(CausticMap& map, double x, double z, const glm::dvec3& power, double radius) {
    if (map.values().empty()) return;
    const glm::dvec2 origin = map.origin();
    const double texel = map.texel_size();
    const glm::ivec2 texels = map.texels();
    const double u = (x - origin.x) / texel, v = (z - origin.y) / texel;
    const double r = radius / texel;  // in texels
    const int i_lo = int(std::ceil(u - 0.5 - r)), i_hi = int(std::floor(u - 0.5 + r));
    const int j_lo = int(std::ceil(v - 0.5 - r)), j_hi = int(std::floor(v - 0.5 + r));
    const double inv_r2 = 1.0 / (r * r);
    const auto weight = [&](int i, int j) {
        const double du = i + 0.5 - u, dv = j + 0.5 - v;
        return std::max(0.0, 1.0 - (du * du + dv * dv) * inv_r2);
    };
    double sum = 0.0;
    for (int j = j_lo; j <= j_hi; ++j)
        for (int i = i_lo; i <= i_hi; ++i) sum += weight(i, j);
    const double area = texel * texel;
    if (!(sum > 0)) {
        const int i = int(std::floor(u)), j = int(std::floor(v));
        if (i >= 0 && j >= 0 && i < texels.x && j < texels.y) map.add(i, j, power / area);
        return;
    }
    const glm::dvec3 scale = power / (sum * area);
    for (int j = std::max(j_lo, 0); j <= std::min(j_hi, texels.y - 1); ++j) {
        for (int i = std::max(i_lo, 0); i <= std::min(i_hi, texels.x - 1); ++i) {
            const double w = weight(i, j);
            if (w > 0) map.add(i, j, w * scale);
        }
    }
}

template <class T>
CausticMap build_photon_map(const RenderSettings& settings, const LiquidSurface& liquid,
                            PhotonStats* stats) {
    Stopwatch watch;
    CausticMap map = CausticMap::over_board(settings);
    PhotonStats counted;
    const std::int64_t photons = std::max<std::int64_t>(0, settings.caustics.photons);
    if (settings.light.type == LightType::none || photons == 0) {
        if (stats) *stats = counted;
        return map;
    }
    const PhotonSetup<T> setup(settings, liquid);
    const Emitter& emitter = setup.emitter;
    const PhotonTracer<T>& tracer = setup.tracer;
    counted.emitted = photons;
    counted.emitted_power = emitter.power() * double(photons);

    const std::int64_t blocks = (photons + photon_block_size - 1) / photon_block_size;
    for (std::int64_t wave = 0; wave < blocks; wave += blocks_per_wave) {
        const std::int64_t wave_end = std::min(blocks, wave + blocks_per_wave);
        std::vector<BlockResult> results(std::size_t(wave_end - wave));
        tbb::parallel_for(
            tbb::blocked_range<std::int64_t>(wave, wave_end, 1), [&](const auto& range) {
                for (std::int64_t block = range.begin(); block != range.end(); ++block) {
                    BlockResult& result = results[std::size_t(block - wave)];
                    const std::int64_t first = block * photon_block_size;
                    const std::int64_t last = std::min(photons, first + photon_block_size);
                    for (std::int64_t i = first; i < last; ++i) {
                        PhotonRng rng{std::uint64_t(i)};
                        const Emitted e = emitter.emit(rng);
                        if (!emitter.meets_box(e)) continue;
                        ++result.through_box;
                        result.box_power += emitter.power();
                        NoPhotonEvents none;
                        if (const auto deposit =
                                tracer.trace(e.origin, e.direction, emitter.power(), rng, none)) {
                            result.deposits.push_back(*deposit);
                        }
                    }
                }
            });
        for (const BlockResult& result : results) {
            counted.through_box += result.through_box;
            counted.box_power += result.box_power;
            for (const Deposit& deposit : result.deposits) {
                ++counted.on_floor;
                counted.floor_power += deposit.power;
                splat(map, deposit.x, deposit.z, deposit.power, settings.caustics.kernel_radius);
            }
        }
    }
    counted.seconds = watch.seconds();
    if (stats) *stats = counted;
    return map;
}

template <class T>
std::vector<PhotonRecord> record_photons(const RenderSettings& settings,
                                         const LiquidSurface& liquid,
                                         std::span<const std::int64_t> photons) {
    std::vector<PhotonRecord> records(photons.size());
    if (settings.light.type == LightType::none || photons.empty()) return records;
    const PhotonSetup<T> setup(settings, liquid);
    const Emitter& emitter = setup.emitter;
    const PhotonTracer<T>& tracer = setup.tracer;
    tbb::parallel_for(std::size_t(0), photons.size(), [&](std::size_t k) {
        PhotonRecord& record = records[k];
        PhotonRng rng{std::uint64_t(photons[k])};
        const Emitted e = emitter.emit(rng);
        if (!emitter.meets_box(e)) return;
        record.outcome = PhotonRecord::lost;
        PhotonRecorder recorder{record};
        if (const auto deposit =
                tracer.trace(e.origin, e.direction, emitter.power(), rng, recorder)) {
            record.outcome = PhotonRecord::deposited;
            record.x = deposit->x;
            record.z = deposit->z;
            record.power = deposit->power;
        }
    });
    return records;
}

template CausticMap build_photon_map<float>(const RenderSettings&, const LiquidSurface&,
                                            PhotonStats*);
template CausticMap build_photon_map<double>(const RenderSettings&, const LiquidSurface&,
                                             PhotonStats*);
template std::vector<PhotonRecord> record_photons<float>(const RenderSettings&,
                                                         const LiquidSurface&,
                                                         std::span<const std::int64_t>);
template std::vector<PhotonRecord> record_photons<double>(const RenderSettings&,
                                                          const LiquidSurface&,
                                                          std::span<const std::int64_t>);

}  // namespace lbmtrace::render
