#include "reference/lbm/simulation.h"

#include <cmath>
#include <type_traits>

#include <glm/geometric.hpp>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "common/cell_flags.h"
#include "common/errors.h"
#include "common/plausibility.h"
#include "reference/lbm/bubbles.h"
#include "reference/lbm/free_surface.h"
#include "reference/lbm/initial_state.h"
#include "reference/lbm/stream_collide.h"

namespace lbmtrace::lbm {

namespace {

template <class T>
struct CellMoments {
    double rho = 0;
    glm::dvec3 u{0.0};
};

/// Density and physical velocity of one cell's post-collision distributions, summed in double.
template <class T>
CellMoments<T> cell_moments(const LatticeState<T>& state, const CollisionParams<T>& p,
                            std::int64_t cell) {
    double f[19];
    for (int i = 0; i < d3q19::q; ++i) f[i] = double(state.f(state.current, i)[cell]);
    double rho, jx, jy, jz;
    moments(f, rho, jx, jy, jz);
    CellMoments<T> m;
    m.rho = double(rho);
    m.u = glm::dvec3(double(jx), double(jy), double(jz)) / double(rho);
    m.u -= 0.5 * glm::dvec3(double(p.gx), double(p.gy), double(p.gz));  // Guo: u = j / rho - g / 2
    return m;
}

}  // namespace

template <class T>
Simulation<T>::Simulation(const Scene& scene, const SimulationOptions& options)
    : scene_(scene), options_(options) {
    const DomainFacts facts =
        initialise(state_, scene_, options_.full_pipeline, options_.two_buffers);
    plan_ = plan_simulation(scene_, facts, options_.full_pipeline);
    has_liquid_ = facts.has_liquid;
    free_surface_ = plan_.free_surface;
    with_force_ = plan_.force;
    if (free_surface_) update_active_rows(state_);
    if (plan_.bubbles)
        initialise_bubbles(state_);
    else
        state_.bubble = {};  // without the bubble model no one reads the labels: 4 B a cell
    params_ = make_collision_params<T>(scene_.physics, options_.clamp_velocity);
    const PlausibleRange range = plausible_range(scene_);
    params_.plausible_u2 = T(range.max_speed * range.max_speed);
    params_.plausible_rho_min = T(range.min_density);
    params_.plausible_rho_max = T(range.max_density);
    initial_mass_ = stats().mass;
}

template <class T>
void Simulation<T>::advance(int steps) {
    for (int i = 0; i < steps; ++i) sweep_step();
}

template <class T>
void Simulation<T>::sweep_step() {
    if (!has_liquid_) {  // nothing moves in an all-gas domain
        ++step_;
        return;
    }
    SweepStages stages;
    stages.force = with_force_;
    stages.free_surface = free_surface_;
    stages.periodic_exchange = plan_.periodic_exchange;
    const SweepReport report = stream_collide(state_, params_, scene_.physics.collision, stages);
    ++step_;
    clamped_ += report.clamped;
    if (report.unstable) {
        settle_in_place(state_);
        report_instability();
    }
    if (report.implausible) {
        // Only a message reads the state; a counted step keeps the in-place pair going.
        if (options_.strict) {
            settle_in_place(state_);
            throw InstabilityError(describe_implausible() + " (--strict)");
        }
        if (implausible_steps_++ == 0 && options_.warn) {
            settle_in_place(state_);
            options_.warn(describe_implausible() +
                          "; not a result: stop with --strict (later steps are counted only)");
        }
    }
    if (free_surface_) convert_and_redistribute(state_, scene_.physics, params_, with_force_);
    if (plan_.bubbles) update_bubbles(state_);
}

namespace {

/// The first liquid cell (in index order) whose moments `wanted(m, speed)` picks, as a message
/// from `describe(x, y, z, type name, m, speed)`; empty when there is none.
template <class T, class Wanted, class Describe>
std::string first_liquid_cell(const LatticeState<T>& state, const CollisionParams<T>& p,
                              Wanted&& wanted, Describe&& describe) {
    const GridShape& s = state.shape;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                if (!is_liquid(state.flags[cell])) continue;
                const CellMoments<T> m = cell_moments(state, p, cell);
                const double speed = std::sqrt(glm::dot(m.u, m.u));
                if (wanted(m, speed))
                    return describe(x, y, z, cell_type_name(state.flags[cell]), m, speed);
            }
    return {};
}

}  // namespace

template <class T>
void Simulation<T>::report_instability() const {
    const std::string message = first_liquid_cell(
        state_, params_,
        [](const CellMoments<T>& m, double speed) {
            return !(m.rho > 0 && speed * speed <= 1.0 / 3.0);
        },
        [&](int x, int y, int z, const char* type, const CellMoments<T>& m, double speed) {
            return fmt::format(
                "{}: unstable at step {}, cell ({}, {}, {}) [{}]: rho = {:.6g}, u = ({:.4g}, "
                "{:.4g}, {:.4g}), |u| = {:.4g} (stable needs rho > 0 and |u| <= 1/sqrt(3) = "
                "0.5774); raise tau, lower gravity or wall speeds, or try smagorinsky",
                scene_.name, step_, x, y, z, type, m.rho, m.u.x, m.u.y, m.u.z, speed);
        });
    if (!message.empty()) throw InstabilityError(message);
    throw InstabilityError(
        fmt::format("{}: unstable at step {} (no single cell identified)", scene_.name, step_));
}

template <class T>
std::string Simulation<T>::describe_implausible() const {
    const PlausibleRange range = plausible_range(scene_);
    const std::string message = first_liquid_cell(
        state_, params_,
        [&](const CellMoments<T>& m, double speed) {
            return !(speed <= range.max_speed && m.rho >= range.min_density &&
                     m.rho <= range.max_density);
        },
        [&](int x, int y, int z, const char* type, const CellMoments<T>& m, double speed) {
            return fmt::format(
                "{}: implausible flow at step {}, cell ({}, {}, {}) [{}]: rho = {:.6g}, |u| = "
                "{:.4g} ({:.2f} x the drive speed); {}",
                scene_.name, step_, x, y, z, type, m.rho, speed,
                range.drive_speed > 0 ? speed / range.drive_speed : 0.0, range.describe());
        });
    if (!message.empty()) return message;
    return fmt::format("{}: implausible flow at step {}; {}", scene_.name, step_, range.describe());
}

template <class T>
SimulationStats Simulation<T>::stats() const {
    settle();
    const GridShape& s = state_.shape;
    struct Row {
        double mass = 0, max_u2 = 0;
        std::int64_t fluid = 0, interface = 0, gas = 0;
    };
    std::vector<Row> rows(std::size_t(s.ny) * s.nz);
    tbb::parallel_for(0, s.ny * s.nz, [&](int row) {
        const int y = row % s.ny, z = row / s.ny;
        Row r;
        for (int x = 0; x < s.nx; ++x) {
            const std::int64_t cell = s.index(x, y, z);
            const std::uint8_t type = state_.flags[cell] & cell_type_mask;
            if (free_surface_) r.mass += double(state_.excess.at(x, y, z));
            if (type == cell_gas) ++r.gas;
            if (!is_liquid(type)) continue;
            const CellMoments<T> m = cell_moments(state_, params_, cell);
            if (type == cell_fluid) {
                ++r.fluid;
                r.mass += m.rho;
            } else {
                ++r.interface;
                r.mass += double(state_.mass[cell]);
            }
            r.max_u2 = std::max(r.max_u2, glm::dot(m.u, m.u));
        }
        rows[row] = r;
    });
    SimulationStats out;
    out.step = step_;
    double max_u2 = 0;
    for (const Row& r : rows) {  // fixed order: the same sum for any thread count
        out.mass += r.mass;
        out.fluid += r.fluid;
        out.interface += r.interface;
        out.gas += r.gas;
        max_u2 = std::max(max_u2, r.max_u2);
    }
    out.max_velocity = std::sqrt(max_u2);
    out.mass_drift = initial_mass_ > 0 ? (out.mass - initial_mass_) / initial_mass_ : 0.0;
    out.clamped = clamped_;
    return out;
}

template <class T>
Snapshot Simulation<T>::snapshot() const {
    settle();
    const GridShape& s = state_.shape;
    Snapshot snap;
    snap.nx = s.nx, snap.ny = s.ny, snap.nz = s.nz;
    const std::int64_t n = s.interior_cells();
    snap.fill.assign(n, 0.0f);
    snap.density.assign(n, 0.0f);
    snap.velocity.assign(n, {0.0f, 0.0f, 0.0f});
    snap.flags.assign(n, cell_gas);
    snap.flags_background = cell_gas;
    tbb::parallel_for(0, s.nz, [&](int z) {
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                const std::int64_t out = snap.index(x, y, z);
                const std::uint8_t type = state_.flags[cell] & cell_type_mask;
                snap.flags[out] = type;
                if (!is_liquid(type)) continue;
                const CellMoments<T> m = cell_moments(state_, params_, cell);
                snap.density[out] = float(m.rho);
                snap.velocity[out] = {float(m.u.x), float(m.u.y), float(m.u.z)};
                snap.fill[out] = free_surface_ ? float(state_.fill[cell]) : 1.0f;
            }
    });
    snap.step = step_;
    snap.scene = scene_.name;
    snap.precision = std::is_same_v<T, float> ? "float" : "double";
    snap.tau = scene_.physics.tau;
    snap.gravity = {scene_.physics.gravity.x, scene_.physics.gravity.y, scene_.physics.gravity.z};
    return snap;
}

template <class T>
std::uint8_t Simulation<T>::cell_type(int x, int y, int z) const {
    return state_.flags[state_.shape.index(x, y, z)] & cell_type_mask;
}

template <class T>
double Simulation<T>::density(int x, int y, int z) const {
    settle();
    return cell_moments(state_, params_, state_.shape.index(x, y, z)).rho;
}

template <class T>
glm::dvec3 Simulation<T>::velocity(int x, int y, int z) const {
    settle();
    return cell_moments(state_, params_, state_.shape.index(x, y, z)).u;
}

template <class T>
double Simulation<T>::fill(int x, int y, int z) const {
    const std::int64_t cell = state_.shape.index(x, y, z);
    if (free_surface_) return double(state_.fill[cell]);
    return (state_.flags[cell] & cell_type_mask) == cell_fluid ? 1.0 : 0.0;
}

template <class T>
double Simulation<T>::mass(int x, int y, int z) const {
    const std::int64_t cell = state_.shape.index(x, y, z);
    const std::uint8_t type = state_.flags[cell] & cell_type_mask;
    if (type == cell_fluid) return density(x, y, z);
    if (type == cell_interface) return double(state_.mass[cell]);
    return 0.0;
}

template <class T>
double Simulation<T>::distribution(int i, int x, int y, int z) const {
    settle();
    return double(state_.f(state_.current, i)[state_.shape.index(x, y, z)]);
}

template <class T>
void Simulation<T>::set_distribution(int i, int x, int y, int z, double value) {
    settle();
    state_.f(state_.current, i)[state_.shape.index(x, y, z)] = T(value);
}

template class Simulation<float>;
template class Simulation<double>;

}  // namespace lbmtrace::lbm
