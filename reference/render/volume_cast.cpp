#include "reference/render/volume_cast.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

namespace lbmtrace::render {

namespace {

template <class T>
bool finite(const glm::vec<3, T>& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

template <class T>
void check_ray(const DdaRay<T>& ray) {
    if (!finite(ray.origin) || !finite(ray.direction))
        throw std::invalid_argument("cast: ray origin and direction must be finite");
    if (ray.direction == glm::vec<3, T>(0))
        throw std::invalid_argument("cast: ray direction is zero");
}

}  // namespace

template <class T>
void check_cast_settings(const CastSettings<T>& settings) {
    if (!(settings.step > 0) || !std::isfinite(settings.step))
        throw std::invalid_argument("cast: step " + std::to_string(settings.step) +
                                    " must be positive and finite");
    if (settings.bisection_steps < 0)
        throw std::invalid_argument("cast: bisection_steps " +
                                    std::to_string(settings.bisection_steps) + " must be >= 0");
    if (settings.compute_normal &&
        (!(settings.normal_step > 0) || !std::isfinite(settings.normal_step)))
        throw std::invalid_argument("cast: normal_step " + std::to_string(settings.normal_step) +
                                    " must be positive and finite");
}

template <class T>
glm::vec<3, T> central_difference_normal(const Volume<T>& volume, const glm::vec<3, T>& p, T h) {
    using Vec3 = glm::vec<3, T>;
    Vec3 gradient(0);
    for (int a = 0; a < 3; ++a) {
        Vec3 offset(0);
        offset[a] = h;
        gradient[a] = (volume.sample(p + offset) - volume.sample(p - offset)) / (T(2) * h);
    }
    const T length = glm::length(gradient);
    if (!(length > 0) || !std::isfinite(length)) return Vec3(0);
    return -gradient / length;
}

template <class T>
CastHit<T> cast_ray(const Volume<T>& volume, T iso, const DdaRay<T>& ray,
                    const CastSettings<T>& settings) {
    check_ray(ray);
    check_cast_settings(settings);
    CastHit<T> result;
    const std::optional<RaySegment<T>> segment = clip_to_grid(volume.dual_grid(), ray);
    if (!segment) return result;
    result.t_in = segment->t_in;
    result.t_out = segment->t_out;

    // Steps of `step` cells along the ray; the last sample lands exactly on t_out.
    const T dt = settings.step / glm::length(ray.direction);
    const T span = segment->t_out - segment->t_in;
    const double steps_real = std::ceil(double(span) / double(dt));
    if (!(steps_real < 1e15))
        throw std::invalid_argument("cast: step " + std::to_string(settings.step) +
                                    " is too small for the ray's range");
    const std::int64_t steps = std::max<std::int64_t>(1, std::int64_t(steps_real));
    auto t_at = [&](std::int64_t k) {
        return k >= steps ? segment->t_out : segment->t_in + T(k) * dt;
    };
    auto value_at = [&](T t) {
        ++result.samples;
        return volume.sample(ray.at(t)) - iso;
    };

    T t_a = t_at(0);
    T v_a = value_at(t_a);
    const bool inside = v_a >= 0;
    result.starts_inside = inside;
    for (std::int64_t k = 1; k <= steps; ++k) {
        const T t_b = t_at(k);
        T v_b = value_at(t_b);
        if ((v_b >= 0) == inside) {
            t_a = t_b;
            v_a = v_b;
            continue;
        }
        // Bracket [t_a, t_b]: v_a on the start side, v_b on the other.
        T lo = t_a, hi = t_b;
        for (int n = 0; n < settings.bisection_steps; ++n) {
            const T mid = lo + (hi - lo) / T(2);
            if (!(mid > lo && mid < hi)) break;  // bracket at rounding width
            const T v_mid = value_at(mid);
            if ((v_mid >= 0) == inside) {
                lo = mid;
                v_a = v_mid;
            } else {
                hi = mid;
                v_b = v_mid;
            }
        }
        // One value is >= 0 and the other < 0, so v_a - v_b != 0 and the weight lies in [0, 1].
        const T weight = std::clamp(v_a / (v_a - v_b), T(0), T(1));
        result.hit = true;
        result.t_before = lo;
        result.t_after = hi;
        result.t = std::clamp(lo + (hi - lo) * weight, lo, hi);
        result.position = ray.at(result.t);
        if (settings.compute_normal) {
            result.normal =
                central_difference_normal(volume, result.position, settings.normal_step);
            result.samples += 6;
        }
        return result;
    }
    return result;
}

#define LBMTRACE_INSTANTIATE_CAST(T)                                                               \
    template glm::vec<3, T> central_difference_normal(const Volume<T>&, const glm::vec<3, T>&, T); \
    template void check_cast_settings(const CastSettings<T>&);                                     \
    template CastHit<T> cast_ray(const Volume<T>&, T, const DdaRay<T>&, const CastSettings<T>&);

LBMTRACE_INSTANTIATE_CAST(float)
LBMTRACE_INSTANTIATE_CAST(double)

#undef LBMTRACE_INSTANTIATE_CAST

}  // namespace lbmtrace::render
