#pragma once
// Published answers the simulation is measured against, shared by the validation tests and
// `report --scene validation`: data, not code, so both measure against the same numbers.
#include <algorithm>
#include <array>
#include <vector>

namespace lbmtrace::validation_data {

/// Ghia, Ghia & Shin, J. Comput. Phys. 48 (1982) 387-411, Table I, Re = 100: u along the
/// vertical line through the geometric centre (x = 0.5), lid at y = 1 moving at u = 1.
inline constexpr std::array<double, 17> ghia_y = {1.0000, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516,
                                                  0.7344, 0.6172, 0.5000, 0.4531, 0.2813, 0.1719,
                                                  0.1016, 0.0703, 0.0625, 0.0547, 0.0000};
inline constexpr std::array<double, 17> ghia_u = {
    1.00000,  0.84123,  0.78871,  0.73722,  0.68717,  0.23151,  0.00332,  -0.13641, -0.20581,
    -0.21090, -0.15662, -0.10150, -0.06434, -0.04775, -0.04192, -0.03717, 0.00000};

/// u_x / U on the cavity's vertical centre line at height y in [0, 1], interpolated linearly
/// between `centre` (u_x / U at the cell centres y = (j + 1/2) / n, j = 0..n-1) and the walls'
/// values, 0 at y = 0 and 1 (the lid) at y = 1: what Ghia's points are compared with.
inline double centre_line_at(const std::vector<double>& centre, double y) {
    const std::size_t n = centre.size();
    std::vector<double> ys{0.0}, us{0.0};
    for (std::size_t j = 0; j < n; ++j) {
        ys.push_back((double(j) + 0.5) / double(n));
        us.push_back(centre[j]);
    }
    ys.push_back(1.0);
    us.push_back(1.0);
    const auto it = std::upper_bound(ys.begin(), ys.end(), y);
    const std::size_t hi = std::min<std::size_t>(std::size_t(it - ys.begin()), ys.size() - 1);
    const std::size_t lo = hi - 1;
    const double s = (y - ys[lo]) / (ys[hi] - ys[lo]);
    return us[lo] + s * (us[hi] - us[lo]);
}

/// J. C. Martin and W. J. Moyce (1952), "Part IV. An experimental study of the collapse of
/// liquid columns on a rigid horizontal plane", Phil. Trans. R. Soc. Lond. A 244, 312-324,
/// Figure 3, the n^2 = 2, a = 2.25 in series, Z = x / a against T = t sqrt(2 g / a), as digitised
/// in PySPH (github.com/pypr/pysph, pysph/examples/db_exp_data.py, `mm_data_2`); the points with
/// T <= 3.
struct SurgePoint {
    double T, Z;
};
inline constexpr std::array<SurgePoint, 4> martin_moyce = {
    {{0.832, 1.217}, {1.219, 1.474}, {1.997, 2.292}, {2.547, 2.995}}};

}  // namespace lbmtrace::validation_data
