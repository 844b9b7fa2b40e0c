#pragma once
// Fill levels on the cell centres, their trilinear interpolant and the dual grid the tracer
// walks. Cell (i, j, k) has its centre at (i + 0.5, j + 0.5, k + 0.5); values outside the domain
// are 0, so every liquid body is closed.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace lbmtrace::render {

/// Dual cells (i, j, k) with lower <= (i, j, k) < upper per axis. Dual cell (i, j, k) is the box
/// [i + 0.5, i + 1.5] x [j + 0.5, j + 1.5] x [k + 0.5, k + 1.5] between the centres of cells
/// i..i+1, j..j+1, k..k+1; the grid's box is [lower + 0.5, upper + 0.5].
struct DualGrid {
    glm::ivec3 lower{0};
    glm::ivec3 upper{0};

    bool empty() const { return !(lower.x < upper.x && lower.y < upper.y && lower.z < upper.z); }
    bool contains(const glm::ivec3& dual_cell) const {
        return dual_cell.x >= lower.x && dual_cell.y >= lower.y && dual_cell.z >= lower.z &&
               dual_cell.x < upper.x && dual_cell.y < upper.y && dual_cell.z < upper.z;
    }
    template <class T>
    glm::vec<3, T> box_min() const {
        return glm::vec<3, T>(lower) + T(0.5);
    }
    template <class T>
    glm::vec<3, T> box_max() const {
        return glm::vec<3, T>(upper) + T(0.5);
    }
};

/// The smallest and largest of a set of values.
template <class T>
struct ValueRange {
    T min{0};
    T max{0};
    /// Whether `iso` lies in [min, max]: only then can an interpolant of these values reach it.
    bool contains(T iso) const { return min <= iso && iso <= max; }
};

/// The range of a dual cell's 8 corner values; the trilinear interpolant stays inside it.
template <class T>
ValueRange<T> value_range(const std::array<T, 8>& corners) {
    ValueRange<T> r{corners[0], corners[0]};
    for (std::size_t n = 1; n < 8; ++n) {
        r.min = std::min(r.min, corners[n]);
        r.max = std::max(r.max, corners[n]);
    }
    return r;
}

/// The trilinear interpolant of a dual cell's corners at `local` in [0, 1]^3 (the position
/// relative to the cell's corner 0). Corner n sits at (n & 1, (n >> 1) & 1, (n >> 2) & 1).
template <class T>
T trilinear(const std::array<T, 8>& c, const glm::vec<3, T>& local) {
    const T x = local.x, y = local.y, z = local.z;
    const T c00 = c[0] + x * (c[1] - c[0]), c10 = c[2] + x * (c[3] - c[2]);
    const T c01 = c[4] + x * (c[5] - c[4]), c11 = c[6] + x * (c[7] - c[6]);
    const T c0 = c00 + y * (c10 - c00), c1 = c01 + y * (c11 - c01);
    return c0 + z * (c1 - c0);
}

/// A scalar field on the cells of an nx x ny x nz domain (fill levels, or any user grid) with
/// its trilinear interpolant; templated on the scalar type so float and double builds compare.
template <class T>
class Volume {
  public:
    using Vec3 = glm::vec<3, T>;

    Volume() = default;
    /// All values 0.
    explicit Volume(const glm::ivec3& cells);
    /// Values at index x + nx * (y + ny * z), as in Snapshot. Throws std::invalid_argument for
    /// negative counts, a size that does not match or a value that is not finite.
    Volume(const glm::ivec3& cells, std::span<const float> values);
    Volume(const glm::ivec3& cells, std::span<const double> values);

    glm::ivec3 cells() const { return cells_; }
    const std::vector<T>& values() const { return values_; }
    /// Cell (i, j, k) must lie inside the domain.
    void set(const glm::ivec3& cell, T value) { values_[index(cell)] = value; }

    /// The value of cell (i, j, k); 0 outside the domain.
    T value(int i, int j, int k) const {
        if (i < 0 || j < 0 || k < 0 || i >= cells_.x || j >= cells_.y || k >= cells_.z) return T(0);
        return values_[index({i, j, k})];
    }
    T value(const glm::ivec3& cell) const { return value(cell.x, cell.y, cell.z); }

    /// The 8 values at the corners of a dual cell (any index; 0 outside), in trilinear()'s order.
    std::array<T, 8> corners(const glm::ivec3& dual_cell) const {
        const int i = dual_cell.x, j = dual_cell.y, k = dual_cell.z;
        if (i >= 0 && j >= 0 && k >= 0 && i + 1 < cells_.x && j + 1 < cells_.y &&
            k + 1 < cells_.z) {
            // Interior: no bounds tests.
            const std::int64_t sy = cells_.x, sz = std::int64_t(cells_.x) * cells_.y;
            const T* v = values_.data() + index(dual_cell);
            return {v[0], v[1], v[sy], v[sy + 1], v[sz], v[sz + 1], v[sz + sy], v[sz + sy + 1]};
        }
        return {value(i, j, k),         value(i + 1, j, k),        value(i, j + 1, k),
                value(i + 1, j + 1, k), value(i, j, k + 1),        value(i + 1, j, k + 1),
                value(i, j + 1, k + 1), value(i + 1, j + 1, k + 1)};
    }
    /// The trilinear interpolant at world position p (cells), 0 far outside.
    T sample(const Vec3& p) const;

    /// Every dual cell that can hold the iso-surface: from the centre of cell -1 (at -0.5) to
    /// the centre of cell n (at n + 0.5), so surfaces touching the domain's faces are found.
    DualGrid dual_grid() const { return {glm::ivec3(-1), cells_}; }

    /// The dual cell whose box holds p (on a shared face, the one on the + side).
    static glm::ivec3 dual_cell_at(const Vec3& p) {
        return {int(std::floor(p.x - T(0.5))), int(std::floor(p.y - T(0.5))),
                int(std::floor(p.z - T(0.5)))};
    }
    /// World position of a dual cell's corner 0, the centre of cell `dual_cell`.
    static Vec3 dual_cell_origin(const glm::ivec3& dual_cell) { return Vec3(dual_cell) + T(0.5); }

  private:
    std::int64_t index(const glm::ivec3& c) const {
        return c.x + std::int64_t(cells_.x) * (c.y + std::int64_t(cells_.y) * c.z);
    }
    template <class U>
    void assign(std::span<const U> values);

    glm::ivec3 cells_{0};
    std::vector<T> values_;
};

extern template class Volume<float>;
extern template class Volume<double>;

}  // namespace lbmtrace::render
