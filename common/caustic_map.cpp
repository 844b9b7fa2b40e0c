#include "common/caustic_map.h"

#include <algorithm>

#include <cmath>
#include <glm/common.hpp>
#include <stdexcept>

namespace lbmtrace::render {

CausticMap::CausticMap(const glm::dvec2& origin, double texel_size, const glm::ivec2& texels)
    : origin_(origin), texel_(texel_size), texels_(texels) {
    if (!(texel_size > 0) || texels.x < 1 || texels.y < 1)
        throw std::invalid_argument("CausticMap: texel size must be > 0 and texels >= 1");
    values_.assign(std::size_t(texels.x) * std::size_t(texels.y), glm::dvec3(0.0));
}

CausticMap CausticMap::over_board(const RenderSettings& settings) {
    const Chessboard& board = settings.chessboard;
    const glm::ivec2 texels = glm::max(settings.caustics.texels, glm::ivec2(1));
    const double texel =
        std::max(board.extent.x, board.extent.y) / std::max(1, settings.caustics.resolution);
    return CausticMap({board.origin.x, board.origin.z}, texel, texels);
}

glm::dvec2 CausticMap::texel_centre(int i, int j) const {
    return origin_ + texel_ * (glm::dvec2(i, j) + 0.5);
}

glm::dvec3 CausticMap::irradiance(double x, double z) const {
    if (values_.empty()) return glm::dvec3(0.0);
    const double u = (x - origin_.x) / texel_, v = (z - origin_.y) / texel_;
    if (!(u >= 0 && v >= 0 && u < texels_.x && v < texels_.y)) return glm::dvec3(0.0);
    const double fu = u - 0.5, fv = v - 0.5;
    const double iu = std::floor(fu), iv = std::floor(fv);
    const double au = fu - iu, av = fv - iv;
    const auto clamp_x = [&](int i) { return std::clamp(i, 0, texels_.x - 1); };
    const auto clamp_z = [&](int j) { return std::clamp(j, 0, texels_.y - 1); };
    const int i0 = clamp_x(int(iu)), i1 = clamp_x(int(iu) + 1);
    const int j0 = clamp_z(int(iv)), j1 = clamp_z(int(iv) + 1);
    const glm::dvec3 bottom = (1 - au) * at(i0, j0) + au * at(i1, j0);
    const glm::dvec3 top = (1 - au) * at(i0, j1) + au * at(i1, j1);
    return (1 - av) * bottom + av * top;
}

glm::dvec3 CausticMap::total_power() const {
    glm::dvec3 sum(0.0);
    for (const glm::dvec3& value : values_) sum += value;
    return sum * (texel_ * texel_);
}

}  // namespace lbmtrace::render
