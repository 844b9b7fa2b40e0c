#include "gpu/cl/lbm_simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "common/cell_flags.h"
#include "common/checkpoint_file.h"
#include "common/errors.h"
#include "common/initial_state.h"
#include "common/lattice.h"
#include "gpu/cl/cl_gas_regions.h"

namespace lbmtrace::cl_sources {
extern const char* const lbm_source;
extern const char* const lattice_defines_source;
}  // namespace lbmtrace::cl_sources

namespace lbmtrace::gpu {

namespace {

/// Directions that cross one face of an axis into the interior (lbm.cl's PULLED_PER_FACE, from
/// the same table): those with e_x = 1 cross the low x face.
constexpr std::size_t pulled_per_face = [] {
    std::size_t n = 0;
    for (int i = 1; i < d3q19::q; ++i) n += d3q19::e[i][0] == 1;
    return n;
}();
/// Work-items in a group of the ghost kernels: a row of a face, or a part of it (a group of
/// more than 256 may not fit a GPU; the kernels skip work-items past the row).
constexpr std::size_t ghost_group = 256;

/// The ghost kernels' range over a face whose rows hold `a` cells, `b` rows.
std::array<std::size_t, 3> ghost_range(std::size_t a, std::size_t b) {
    const std::size_t group = std::min(a, ghost_group);
    return {(a + group - 1) / group * group, b, 2 * pulled_per_face};
}

/// A float as an OpenCL C literal that reads back to the same float.
std::string float_literal(float v) {
    return fmt::format("{:.9e}f", double(v));
}

std::string float_list(const std::array<float, 6>& v) {
    std::string out = "{";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + float_literal(v[i]);
    return out + "}";
}

/// Work-group: the longest run along x that divides nx (at most 128), then as many rows along y
/// as keep it within 128 work-items.
std::array<std::size_t, 3> work_group(const GridShape& s) {
    std::size_t lx = 1;
    for (int d = std::min(s.nx, 128); d >= 1; --d)
        if (s.nx % d == 0) {
            lx = std::size_t(d);
            break;
        }
    std::size_t ly = 1;
    for (int d = 1; d <= s.ny; ++d)
        if (s.ny % d == 0 && lx * std::size_t(d) <= 128)
            ly = std::size_t(d);
        else if (lx * std::size_t(d) > 128)
            break;
    return {lx, ly, 1};
}

bool is_liquid(std::uint8_t flags) {
    const std::uint8_t type = flags & lbm::cell_type_mask;
    return type == lbm::cell_fluid || type == lbm::cell_interface;
}

/// The relaxation constants the kernels are compiled with, from the scene's physics (DESIGN.md,
/// "Collision"), rounded to float once.
struct Relaxation {
    float tau = 1, omega_plus = 1, omega_minus = 1;
    float smagorinsky_factor = 0;  ///< 18 sqrt(2) C_s^2
    float gx = 0, gy = 0, gz = 0;
    float clamp_u2 = 0;  ///< --clamp-velocity squared (0: off)
};

Relaxation relaxation(const Physics& physics, double clamp_velocity) {
    Relaxation r;
    r.tau = float(physics.tau);
    r.omega_plus = float(1.0 / physics.tau);
    // TRT: the antisymmetric rate from Ginzburg's magic parameter
    // Lambda = (tau+ - 1/2)(tau- - 1/2); BGK and Smagorinsky relax both parts alike.
    r.omega_minus = physics.collision == CollisionModel::trt
                        ? float(1.0 / (0.5 + physics.trt_magic / (physics.tau - 0.5)))
                        : r.omega_plus;
    const double c = physics.smagorinsky_constant;
    r.smagorinsky_factor = float(18.0 * std::sqrt(2.0) * c * c);
    r.gx = float(physics.gravity.x);
    r.gy = float(physics.gravity.y);
    r.gz = float(physics.gravity.z);
    if (clamp_velocity > 0) r.clamp_u2 = float(clamp_velocity * clamp_velocity);
    return r;
}

/// The port's host copy of the lattice: the storage layout of the kernels (one ghost layer,
/// 19 direction-major blocks of deviations f_i - w_i), filled from the rasterised initial state
/// and then by fetch().
struct HostState {
    GridShape shape;
    std::array<bool, 3> periodic{};
    std::array<glm::dvec3, 6> wall_velocity{};
    int atmosphere_face = -1;
    std::vector<float> distributions;
    std::vector<std::uint8_t> flags, wall_face;
    // Free-surface fields (empty without gas).
    std::vector<float> mass, rho, fill, excess, excess_weight;

    std::int64_t cells() const { return shape.storage_cells(); }
    const float* f(int i) const { return distributions.data() + std::size_t(i) * cells(); }
};

/// The initial state's liquid at rest: equilibrium at its density with the post-collision
/// momentum rho g / 2 that Guo's forcing stores, as deviations from w_i; the tracked mass of
/// interface cells is fill times density.
void start_host_state(HostState& h, const lbm::InitialState& init, const Relaxation& r) {
    h.shape = init.shape;
    h.periodic = init.periodic;
    h.wall_velocity = init.wall_velocity;
    h.atmosphere_face = init.atmosphere_face;
    h.flags = init.flags;
    h.wall_face = init.wall_face;
    const std::int64_t n = h.cells();
    h.distributions.assign(std::size_t(n) * d3q19::q, 0.0f);
    const float ux = 0.5f * r.gx, uy = 0.5f * r.gy, uz = 0.5f * r.gz;
    const float u2 = ux * ux + uy * uy + uz * uz;
    for (std::int64_t cell = 0; cell < n; ++cell) {
        if (!is_liquid(h.flags[cell])) continue;
        const float rho = float(init.density[cell]);
        for (int i = 0; i < d3q19::q; ++i) {
            const float eu = float(d3q19::e[i][0]) * ux + float(d3q19::e[i][1]) * uy +
                             float(d3q19::e[i][2]) * uz;
            h.distributions[std::size_t(i * n + cell)] =
                float(d3q19::w[i]) *
                ((rho - 1.0f) + rho * (3.0f * eu + 4.5f * eu * eu - 1.5f * u2));
        }
    }
    if (!init.free_surface()) return;
    h.mass.assign(std::size_t(n), 0.0f);
    h.rho.resize(std::size_t(n));
    h.fill.resize(std::size_t(n));
    for (std::int64_t cell = 0; cell < n; ++cell) {
        h.rho[cell] = float(init.density[cell]);
        h.fill[cell] = float(init.fill[cell]);
        if ((h.flags[cell] & lbm::cell_type_mask) == lbm::cell_fluid) h.mass[cell] = h.rho[cell];
    }
    const GridShape& s = h.shape;
    for (int z = 0; z < s.nz; ++z)  // ghost cells carry no tracked mass
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                if ((h.flags[cell] & lbm::cell_type_mask) == lbm::cell_interface)
                    h.mass[cell] = h.fill[cell] * h.rho[cell];
            }
    h.excess.assign(std::size_t(n), 0.0f);
    h.excess_weight.assign(std::size_t(n), 0.0f);
}

}  // namespace

struct ClSimulation::Impl {
    Scene scene;
    lbm::SimulationOptions options;
    SimulationPlan plan;
    bool has_liquid = false;
    std::int64_t step = 0;
    std::int64_t clamped = 0;
    double initial_mass = 0;

    ClContext context;
    ClProgram program;
    ClKernel stream_collide, ghosts, busy_rows, active_rows, mark, convert, weigh, gather, finish;
    ClKernel fold, settle_hold, settle_pair, exchange, receive;
    std::array<std::size_t, 3> global{}, local{};
    int vector_width = 1;  ///< cells per work-item of stream-collide (1: the scalar kernel)
    std::array<std::size_t, 3> vector_global{}, vector_local{};

    ClBuffer f[2];
    int current = 0;
    /// One distribution buffer streamed in place (the vector kernel, and not
    /// SimulationOptions::two_buffers); f[1] is then a placeholder of one float.
    bool in_place = false;
    /// In place, after the first sweep of a pair: each value sits where the second reads it.
    bool streamed = false;
    ClBuffer held;  ///< settle's two blocks, allocated when first needed
    ClBuffer flags, wall_face, mass, rho, fill[2], excess, excess_weight, conversion, next_flags;
    ClBuffer near_filling, near_emptying;
    /// Per (y, z) row: it holds an interface cell or excess mass; it or a neighbour row does (the
    /// rows sweeps 4-6 visit, lbm.cl's find_busy_rows).
    ClBuffer busy, active;
    ClBuffer bubble, bubble_rho, status;
    int current_fill = 0;

    /// Host copy: the initial state, then what fetch() last copied back.
    HostState host;
    Relaxation params;
    bool host_fresh = true;
    bool flags_fresh = true;
    /// set_distribution changed the host's distributions: write them before the next step.
    bool host_written = false;
    /// Gas regions of the bubble pressure model, labelled on the host (cl_gas_regions.h).
    ClGasRegions gas;

    Impl(const Scene& s, const lbm::SimulationOptions& o, const std::string& device)
        : scene(s), options(o), context(device) {}

    std::size_t cells() const { return std::size_t(host.cells()); }
    std::string defines() const;
    void upload();
    void upload_bubbles();
    void fetch();
    void fetch_flags();
    /// The periodic ghost copies of flags and fill, and with `distributions` of what the next
    /// sweep pulls across the faces.
    void run_ghosts(bool distributions = true);
    /// In place: the first sweep's pushes across periodic faces to their interior cells.
    void run_fold();
    /// In place, after an odd number of sweeps: back to the post-collision layout.
    void settle();
    /// After set_distribution: the host's distributions to the device, with their ghosts.
    void write_host_distributions() {
        if (!host_written) return;
        context.write(f[current], host.distributions.data(), cells() * d3q19::q * sizeof(float));
        run_ghosts();
        host_written = false;
    }
    [[noreturn]] void report_instability();
    double cell_rho(std::int64_t cell) const;
    /// Every device buffer that holds state, by name (the checkpoint's sections).
    std::vector<std::pair<const char*, ClBuffer*>> state_buffers() {
        return {{"f_0", &f[0]},
                {"f_1", &f[1]},
                {"flags", &flags},
                {"wall_face", &wall_face},
                {"mass", &mass},
                {"rho", &rho},
                {"fill_0", &fill[0]},
                {"fill_1", &fill[1]},
                {"excess", &excess},
                {"excess_weight", &excess_weight},
                {"conversion", &conversion},
                {"next_flags", &next_flags},
                {"near_filling", &near_filling},
                {"near_emptying", &near_emptying},
                {"bubble", &bubble},
                {"bubble_rho", &bubble_rho},
                {"status", &status}};
    }
    glm::dvec3 cell_velocity(std::int64_t cell, double rho) const;
};

std::string ClSimulation::Impl::defines() const {
    const GridShape& s = host.shape;
    const Physics& p = scene.physics;
    std::string d;
    const auto define = [&](const std::string& name, const std::string& value) {
        d += fmt::format("#define {} {}\n", name, value);
    };
    define("NX", std::to_string(s.nx));
    define("NY", std::to_string(s.ny));
    define("NZ", std::to_string(s.nz));
    define("SX", std::to_string(s.sx()));
    define("SY", std::to_string(s.sy()));
    define("CELLS", std::to_string(s.storage_cells()));
    define("VW", std::to_string(vector_width));
    // CPU devices (PoCL) only: __builtin_prefetch is Clang's, not OpenCL C's (whose prefetch()
    // PoCL compiles to nothing), and a GPU's compiler need not know it.
    define("PREFETCH_NEXT_ROW", context.device().type.find("CPU") != std::string::npos ? "1" : "0");
    define("IN_PLACE", std::to_string(int(in_place)));
    define("PERIODIC_X", std::to_string(int(host.periodic[0])));
    define("PERIODIC_Y", std::to_string(int(host.periodic[1])));
    define("PERIODIC_Z", std::to_string(int(host.periodic[2])));
    define("COLLISION_SMAGORINSKY",
           std::to_string(int(p.collision == CollisionModel::smagorinsky)));
    define("OMEGA_PLUS", float_literal(params.omega_plus));
    define("OMEGA_MINUS", float_literal(params.omega_minus));
    define("TAU", float_literal(params.tau));
    define("SMAGORINSKY_FACTOR", float_literal(params.smagorinsky_factor));
    define("WITH_FORCE", std::to_string(int(plan.force)));
    define("GX", float_literal(plan.force ? params.gx : 0.0f));
    define("GY", float_literal(plan.force ? params.gy : 0.0f));
    define("GZ", float_literal(plan.force ? params.gz : 0.0f));
    const bool clamp = options.clamp_velocity > 0;
    define("WITH_CLAMP", std::to_string(int(clamp)));
    define("CLAMP_U2", float_literal(clamp ? params.clamp_u2 : 0.0f));
    std::array<float, 6> ux{}, uy{}, uz{};
    for (int face = 0; face < 6; ++face) {
        ux[face] = float(host.wall_velocity[face].x);
        uy[face] = float(host.wall_velocity[face].y);
        uz[face] = float(host.wall_velocity[face].z);
    }
    define("MOVING_WALLS", std::to_string(int(scene.moving_walls())));
    define("WALL_UX", float_list(ux));
    define("WALL_UY", float_list(uy));
    define("WALL_UZ", float_list(uz));
    define("FREE_SURFACE", std::to_string(int(plan.free_surface)));
    define("KAPPA", float_literal(float(p.kappa)));
    define("SPRAY_FILL", float_literal(float(spray_fill)));
    define("SPRAY_ATTACHED_FILL", float_literal(float(spray_attached_fill)));
    define("EXCESS_NORMAL", std::to_string(int(p.excess_mass == ExcessMassModel::normal)));
    define("BUBBLES", std::to_string(int(plan.bubbles)));
    define("CELL_FLUID", std::to_string(int(lbm::cell_fluid)));
    define("CELL_INTERFACE", std::to_string(int(lbm::cell_interface)));
    define("CELL_GAS", std::to_string(int(lbm::cell_gas)));
    define("CELL_WALL", std::to_string(int(lbm::cell_wall)));
    define("CELL_TYPE_MASK", std::to_string(int(lbm::cell_type_mask)));
    return d;
}

void ClSimulation::Impl::upload() {
    const std::size_t n = cells();
    const std::size_t fbytes = n * 19 * sizeof(float);
    f[0] = context.allocate(fbytes, "distributions 0");
    f[1] = context.allocate(in_place ? sizeof(float) : fbytes, "distributions 1");
    context.write(f[0], host.distributions.data(), fbytes);
    current = 0;
    streamed = false;
    flags = context.allocate(n, "flags");
    context.write(flags, host.flags.data(), n);
    // The kernels read the wall faces only with MOVING_WALLS (some face is a moving wall, as
    // defines() decides): elsewhere one byte stands in.
    wall_face = context.allocate(scene.moving_walls() ? n : 1, "wall faces");
    if (scene.moving_walls()) context.write(wall_face, host.wall_face.data(), n);
    const std::size_t small = sizeof(float);
    const auto field = [&](const std::vector<float>& values, const char* what) {
        ClBuffer b = context.allocate(plan.free_surface ? n * sizeof(float) : small, what);
        if (plan.free_surface) context.write(b, values.data(), n * sizeof(float));
        return b;
    };
    mass = field(host.mass, "mass");
    rho = field(host.rho, "rho");
    fill[0] = field(host.fill, "fill");
    fill[1] = field(host.fill, "fill (next)");
    excess = field(host.excess, "excess mass");
    excess_weight = field(host.excess_weight, "excess weights");
    conversion = context.allocate(plan.free_surface ? n : 1, "conversion marks");
    next_flags = context.allocate(plan.free_surface ? n : 1, "next flags");
    near_filling = context.allocate(plan.free_surface ? n : 1, "cells near a filled cell");
    near_emptying = context.allocate(plan.free_surface ? n : 1, "cells near an emptied cell");
    const std::size_t rows = std::size_t(host.shape.ny) * std::size_t(host.shape.nz);
    busy = context.allocate(plan.free_surface ? rows : 1, "busy rows");
    active = context.allocate(plan.free_surface ? rows : 1, "active rows");
    bubble = context.allocate(sizeof(std::int32_t), "bubble labels");
    bubble_rho = context.allocate(sizeof(float), "bubble densities");
    status = context.allocate(2 * sizeof(std::int32_t), "status");
    if (plan.bubbles) upload_bubbles();
}

void ClSimulation::Impl::upload_bubbles() {
    const std::size_t n = cells();
    if (bubble.bytes() != n * sizeof(std::int32_t))
        bubble = context.allocate(n * sizeof(std::int32_t), "bubble labels");
    context.write(bubble, gas.label.data(), n * sizeof(std::int32_t));
    const std::size_t regions = std::max<std::size_t>(gas.rho.size(), 1);
    if (bubble_rho.bytes() < regions * sizeof(float))
        bubble_rho = context.allocate(2 * regions * sizeof(float), "bubble densities");
    if (!gas.rho.empty()) context.write(bubble_rho, gas.rho.data(), gas.rho.size() * sizeof(float));
}

void ClSimulation::Impl::fetch_flags() {
    if (flags_fresh) return;
    context.read(flags, host.flags.data(), cells());
    flags_fresh = true;
}

void ClSimulation::Impl::fetch() {
    if (host_fresh) return;
    settle();
    const std::size_t n = cells();
    context.read(f[current], host.distributions.data(), n * 19 * sizeof(float));
    fetch_flags();
    if (plan.free_surface) {
        context.read(mass, host.mass.data(), n * sizeof(float));
        context.read(fill[current_fill], host.fill.data(), n * sizeof(float));
        context.read(excess, host.excess.data(), n * sizeof(float));
    }
    host_fresh = true;
}

void ClSimulation::Impl::run_ghosts(bool distributions) {
    const GridShape& s = host.shape;
    const std::size_t extent[3] = {std::size_t(s.sx()), std::size_t(s.sy()), std::size_t(s.sz())};
    ghosts.set_arg(1, f[current]);
    ghosts.set_arg(2, flags);
    ghosts.set_arg(3, fill[current_fill]);
    ghosts.set_arg(4, std::int32_t(distributions));
    for (int axis = 0; axis < 3; ++axis) {
        if (!host.periodic[axis]) continue;
        ghosts.set_arg(0, std::int32_t(axis));
        const std::size_t a = extent[axis == 0 ? 1 : 0], b = extent[axis == 2 ? 1 : 2];
        context.run(ghosts, ghost_range(a, b), {std::min(a, ghost_group), 1, 1});
    }
}

void ClSimulation::Impl::run_fold() {
    const GridShape& s = host.shape;
    const std::size_t extent[3] = {std::size_t(s.sx()), std::size_t(s.sy()), std::size_t(s.sz())};
    fold.set_arg(1, f[0]);
    for (int axis = 2; axis >= 0; --axis) {
        if (!host.periodic[axis]) continue;
        fold.set_arg(0, std::int32_t(axis));
        const std::size_t a = extent[axis == 0 ? 1 : 0], b = extent[axis == 2 ? 1 : 2];
        context.run(fold, ghost_range(a, b), {std::min(a, ghost_group), 1, 1});
    }
}

void ClSimulation::Impl::settle() {
    if (!in_place || !streamed) return;
    const std::size_t n = cells();
    if (held.bytes() == 0) held = context.allocate(2 * n * sizeof(float), "settle blocks");
    settle_hold.set_arg(1, f[0]);
    settle_hold.set_arg(2, held);
    settle_pair.set_arg(1, f[0]);
    settle_pair.set_arg(2, held);
    for (int j = 1; j < d3q19::q; j += 2) {
        settle_hold.set_arg(0, std::int32_t(j));
        context.run(settle_hold, {n, 1, 1}, {0, 0, 0});
        settle_pair.set_arg(0, std::int32_t(j));
        context.run(settle_pair, global, local);
    }
    streamed = false;
    run_ghosts();  // the next first sweep pulls across periodic faces again
}

double ClSimulation::Impl::cell_rho(std::int64_t cell) const {
    double rho = 1.0;
    for (int i = 0; i < 19; ++i) rho += double(host.f(i)[cell]);
    return rho;
}

glm::dvec3 ClSimulation::Impl::cell_velocity(std::int64_t cell, double rho) const {
    glm::dvec3 j(0.0);
    for (int i = 0; i < 19; ++i) {
        const double v = double(host.f(i)[cell]);
        j += v * glm::dvec3(d3q19::e[i][0], d3q19::e[i][1], d3q19::e[i][2]);
    }
    glm::dvec3 u = j / rho;
    if (plan.force)  // Guo: every liquid cell is forced
        u -= 0.5 * glm::dvec3(double(params.gx), double(params.gy), double(params.gz));
    return u;
}

void ClSimulation::Impl::report_instability() {
    fetch();
    const GridShape& s = host.shape;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                if (!is_liquid(host.flags[cell])) continue;
                const double r = cell_rho(cell);
                const glm::dvec3 u = cell_velocity(cell, r);
                const double speed = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
                if (r > 0 && speed * speed <= 1.0 / 3.0) continue;
                throw InstabilityError(fmt::format(
                    "{}: unstable at step {} (OpenCL), cell ({}, {}, {}) [{}]: rho = {:.6g}, u = "
                    "({:.4g}, {:.4g}, {:.4g}), |u| = {:.4g} (stable needs rho > 0 and |u| <= "
                    "1/sqrt(3) = 0.5774); raise tau, lower gravity or wall speeds, or try "
                    "smagorinsky",
                    scene.name, step, x, y, z, lbm::cell_type_name(host.flags[cell]), r, u.x, u.y,
                    u.z, speed));
            }
    throw InstabilityError(fmt::format(
        "{}: unstable at step {} (OpenCL; no single cell identified)", scene.name, step));
}

ClSimulation::ClSimulation(const Scene& scene, const lbm::SimulationOptions& options,
                           const std::string& device)
    : impl_(std::make_unique<Impl>(scene, options, device)) {
    Impl& m = *impl_;
    const lbm::InitialState init = lbm::rasterise_initial_state(m.scene);
    m.plan = plan_simulation(m.scene, init.facts);
    m.has_liquid = init.facts.has_liquid;
    m.params = relaxation(m.scene.physics, options.clamp_velocity);
    start_host_state(m.host, init, m.params);
    if (m.plan.bubbles)
        m.gas = start_gas_regions(m.host.shape, m.host.flags, m.host.fill, m.host.periodic,
                                  m.host.atmosphere_face, m.host.rho);
    for (const int width : {16, 8, 4, 2})
        if (m.host.shape.nx % width == 0) {
            m.vector_width = width;
            break;
        }
    m.in_place = m.vector_width > 1 && !options.two_buffers;
    if (m.host.shape.storage_cells() * 19 >= std::numeric_limits<std::int32_t>::max())
        throw InputError(
            fmt::format("{}: {}x{}x{} cells are too many for the OpenCL port's 32-bit "
                        "indices",
                        m.scene.name, m.host.shape.nx, m.host.shape.ny, m.host.shape.nz));

    // Sizes and constants first, then the lattice tables, then the kernels with their own line
    // numbers, so that a compiler message points into lbm.cl.
    const std::string source = m.defines() + cl_sources::lattice_defines_source +
                               "#line 1 \"lbm.cl\"\n" + cl_sources::lbm_source;
    m.program = m.context.build("lbm.cl", source);
    m.stream_collide = m.context.kernel(
        m.program, m.vector_width > 1 ? "stream_collide_vector" : "stream_collide");
    m.ghosts = m.context.kernel(m.program, "refresh_periodic_ghosts");
    if (m.in_place) {
        m.fold = m.context.kernel(m.program, "fold_periodic_ghosts");
        m.settle_hold = m.context.kernel(m.program, "settle_hold");
        m.settle_pair = m.context.kernel(m.program, "settle_pair");
        if (m.plan.free_surface) {
            m.exchange = m.context.kernel(m.program, "exchange_interface_mass");
            m.receive = m.context.kernel(m.program, "receive_from_droplets");
        }
    }
    if (m.plan.free_surface) {
        m.busy_rows = m.context.kernel(m.program, "find_busy_rows");
        m.active_rows = m.context.kernel(m.program, "mark_active_rows");
        m.mark = m.context.kernel(m.program, "mark_conversions");
        m.convert = m.context.kernel(m.program, "convert_cells");
        m.weigh = m.context.kernel(m.program, "weigh_excess_takers");
        m.gather = m.context.kernel(m.program, "gather_excess_and_fill");
        m.finish = m.context.kernel(m.program, "finish_conversion");
    }
    const GridShape& s = m.host.shape;
    m.global = {std::size_t(s.nx), std::size_t(s.ny), std::size_t(s.nz)};
    m.local = work_group(s);
    m.vector_global = {std::size_t(s.nx / m.vector_width), std::size_t(s.ny), std::size_t(s.nz)};
    // Whole rows of vectors, several rows per group: PoCL runs a work-group as one task, and
    // small groups spend more on scheduling than on cells.
    m.vector_local = work_group(GridShape{s.nx / m.vector_width, s.ny, s.nz});
    m.upload();
    m.run_ghosts();  // the initial state leaves the distributions' periodic ghosts unset
    m.host_fresh = true;
    m.flags_fresh = true;
    m.initial_mass = stats().mass;
}

ClSimulation::~ClSimulation() = default;

void ClSimulation::advance(int steps) {
    for (int i = 0; i < steps; ++i) sweep_step();
}

void ClSimulation::sweep_step() {
    Impl& m = *impl_;
    if (!m.has_liquid) {  // nothing moves in an all-gas domain
        ++m.step;
        return;
    }
    m.write_host_distributions();
    // The rows sweeps 4-6 (and in place the interface pass) visit, one work-item a row; the
    // sweep changes neither flags nor excess, so they are found before it.
    const std::array<std::size_t, 3> rows{m.global[1], m.global[2], 1};
    if (m.plan.free_surface) {
        m.busy_rows.set_arg(0, m.flags);
        m.busy_rows.set_arg(1, m.excess);
        m.busy_rows.set_arg(2, m.busy);
        m.context.run(m.busy_rows, rows, {0, 0, 0});
        m.active_rows.set_arg(0, m.busy);
        m.active_rows.set_arg(1, m.active);
        m.context.run(m.active_rows, rows, {0, 0, 0});
    }
    if (m.plan.free_surface && m.in_place) {
        // The interface pass, then the gas cells' shares from droplets (lbm.cl); the two
        // kernels take the same arguments.
        for (ClKernel* k : {&m.exchange, &m.receive}) {
            k->set_arg(0, m.f[0]);
            k->set_arg(1, m.flags);
            k->set_arg(2, m.mass);
            k->set_arg(3, m.fill[m.current_fill]);
            k->set_arg(4, m.bubble);
            k->set_arg(5, m.bubble_rho);
            k->set_arg(6, m.near_filling);
            k->set_arg(7, m.active);
            k->set_arg(8, std::int32_t(m.streamed));
        }
        m.context.run(m.exchange, m.vector_global, m.vector_local);
        m.context.run(m.receive, rows, {0, 0, 0});
    }
    const int src = m.current, dst = m.in_place ? src : 1 - src;
    ClKernel& sc = m.stream_collide;
    sc.set_arg(0, m.f[src]);
    sc.set_arg(1, m.f[dst]);
    sc.set_arg(2, m.flags);
    sc.set_arg(3, m.wall_face);
    sc.set_arg(4, m.mass);
    sc.set_arg(5, m.rho);
    sc.set_arg(6, m.fill[m.current_fill]);
    sc.set_arg(7, m.bubble);
    sc.set_arg(8, m.bubble_rho);
    sc.set_arg(9, m.status);
    sc.set_arg(10, m.near_filling);
    if (m.vector_width > 1) {
        sc.set_arg(11, std::int32_t(m.streamed));
        m.context.run(sc, m.vector_global, m.vector_local);
    } else {
        m.context.run(sc, m.global, m.local);
    }
    m.current = dst;
    if (m.in_place) m.streamed = !m.streamed;
    // What the first sweep of a pair pushed across periodic faces goes to its cells before the
    // conversions read the distributions.
    if (m.in_place && m.streamed) m.run_fold();
    ++m.step;
    m.host_fresh = false;
    m.flags_fresh = !m.plan.free_surface;

    // The instability check comes between the sweeps, as in the reference.
    std::int32_t status[2];
    m.context.read(m.status, status, sizeof status);
    if (m.options.clamp_velocity > 0) {
        m.clamped += status[1];
        const std::int32_t zero[2] = {0, 0};
        m.context.write(m.status, zero, sizeof zero);
    }
    if (status[0] != 0) {
        m.settle();
        m.report_instability();
    }

    if (m.plan.free_surface) {
        m.mark.set_arg(0, m.flags);
        m.mark.set_arg(1, m.mass);
        m.mark.set_arg(2, m.rho);
        m.mark.set_arg(3, m.conversion);
        m.mark.set_arg(4, m.near_filling);
        m.mark.set_arg(5, m.near_emptying);
        m.mark.set_arg(6, m.fill[m.current_fill]);
        m.mark.set_arg(7, m.active);
        m.context.run(m.mark, m.global, m.local);

        m.convert.set_arg(0, m.flags);
        m.convert.set_arg(1, m.conversion);
        m.convert.set_arg(2, m.f[m.current]);
        m.convert.set_arg(3, m.mass);
        m.convert.set_arg(4, m.rho);
        m.convert.set_arg(5, m.excess);
        m.convert.set_arg(6, m.next_flags);
        m.convert.set_arg(7, m.near_filling);
        m.convert.set_arg(8, m.near_emptying);
        m.convert.set_arg(9, m.f[m.in_place ? 0 : 1 - m.current]);  // in place: not read
        m.convert.set_arg(10, m.fill[m.current_fill]);
        m.convert.set_arg(11, m.bubble);
        m.convert.set_arg(12, m.bubble_rho);
        m.convert.set_arg(13, m.active);
        m.convert.set_arg(14, std::int32_t(m.streamed));
        m.context.run(m.convert, m.global, m.local);

        m.weigh.set_arg(0, m.next_flags);
        m.weigh.set_arg(1, m.excess);
        m.weigh.set_arg(2, m.fill[m.current_fill]);
        m.weigh.set_arg(3, m.excess_weight);
        m.weigh.set_arg(4, m.active);
        m.context.run(m.weigh, m.global, m.local);

        m.gather.set_arg(0, m.next_flags);
        m.gather.set_arg(1, m.excess);
        m.gather.set_arg(2, m.excess_weight);
        m.gather.set_arg(3, m.mass);
        m.gather.set_arg(4, m.rho);
        m.gather.set_arg(5, m.fill[m.current_fill]);
        m.gather.set_arg(6, m.fill[1 - m.current_fill]);
        m.gather.set_arg(7, m.active);
        m.context.run(m.gather, m.global, m.local);
        m.current_fill = 1 - m.current_fill;

        m.finish.set_arg(0, m.next_flags);
        m.finish.set_arg(1, m.excess_weight);
        m.finish.set_arg(2, m.excess);
        m.finish.set_arg(3, m.flags);
        m.finish.set_arg(4, m.conversion);
        m.finish.set_arg(5, m.active);
        m.context.run(m.finish, m.global, m.local);
    }
    // Between the sweeps of a pair the ghost slots hold what the next interface pass and sweep
    // read there; only the flags and fill levels are copied.
    if (!(m.in_place && m.streamed))
        m.run_ghosts();
    else if (m.plan.free_surface)
        m.run_ghosts(false);
    if (m.plan.bubbles) {
        // Region labelling on the host (cl_gas_regions.h; see the class comment). The volumes
        // count the empty share of interface cells, so the fill levels come along.
        m.fetch_flags();
        m.context.read(m.fill[m.current_fill], m.host.fill.data(), m.cells() * sizeof(float));
        update_gas_regions(m.gas, m.host.shape, m.host.flags, m.host.fill, m.host.periodic,
                           m.host.atmosphere_face);
        m.upload_bubbles();
    }
}

void ClSimulation::finish() {
    impl_->context.finish();
}

void ClSimulation::save_state(CheckpointSections& out) const {
    Impl& m = *impl_;
    m.write_host_distributions();
    m.settle();
    for (const auto& [name, buffer] : m.state_buffers()) {
        std::string bytes(buffer->bytes(), '\0');
        m.context.read(*buffer, bytes.data(), bytes.size());
        out.put_bytes(std::string("device.") + name, std::move(bytes));
    }
    // The gas regions are labelled on the host, from the previous step's labels and amounts.
    out.put_vector("host.bubble", m.gas.label);
    out.put_vector("host.bubble_amount", m.gas.amount);
    out.put_vector("host.bubble_volume", m.gas.volume);
    out.put_vector("host.bubble_rho", m.gas.rho);
    out.put_value<std::int32_t>("device.current", m.current);
    out.put_value<std::int32_t>("device.current_fill", m.current_fill);
    out.put_value<std::int64_t>("simulation.step", m.step);
    out.put_value<std::int64_t>("simulation.clamped", m.clamped);
    out.put_value<double>("simulation.initial_mass", m.initial_mass);
}

void ClSimulation::restore_state(const CheckpointSections& in) {
    Impl& m = *impl_;
    for (const auto& [name, buffer] : m.state_buffers()) {
        const std::string section = std::string("device.") + name;
        const std::string& bytes = in.bytes(section);
        // The bubble buffers grow with the number of gas regions; the others have this grid's.
        const bool grows = buffer == &m.bubble || buffer == &m.bubble_rho;
        if (grows && bytes.size() != buffer->bytes())
            *buffer = m.context.allocate(bytes.size(), name);
        if (bytes.size() != buffer->bytes())
            throw InputError(
                fmt::format("checkpoint {}: section '{}' holds {} bytes, this run's "
                            "buffer {}",
                            in.source, section, bytes.size(), buffer->bytes()));
        m.context.write(*buffer, bytes.data(), bytes.size());
    }
    if (m.plan.bubbles) {  // without the bubble model this run has no gas regions to restore
        m.gas.label = in.get_vector<std::int32_t>("host.bubble", m.host.shape.storage_cells());
        m.gas.amount = in.get_vector<double>("host.bubble_amount");
        m.gas.volume =
            in.get_vector<double>("host.bubble_volume", std::int64_t(m.gas.amount.size()));
        m.gas.rho = in.get_vector<float>("host.bubble_rho", std::int64_t(m.gas.amount.size()));
    }
    const auto current = in.get_value<std::int32_t>("device.current");
    const auto current_fill = in.get_value<std::int32_t>("device.current_fill");
    if ((current != 0 && current != 1) || (current_fill != 0 && current_fill != 1))
        throw InputError(fmt::format(
            "checkpoint {}: device.current is {} and device.current_fill {}, expected 0 or 1",
            in.source, current, current_fill));
    m.current = current;
    m.current_fill = current_fill;
    m.step = in.get_value<std::int64_t>("simulation.step");
    m.clamped = in.get_value<std::int64_t>("simulation.clamped");
    m.initial_mass = in.get_value<double>("simulation.initial_mass");
    m.streamed = false;    // save_state settles
    m.host_fresh = false;  // the host copy is fetched again when asked for
    m.flags_fresh = false;
}

const ClGasRegions& ClSimulation::gas_regions() const {
    return impl_->gas;
}

std::int64_t ClSimulation::steps_done() const {
    return impl_->step;
}
bool ClSimulation::free_surface() const {
    return impl_->plan.free_surface;
}
bool ClSimulation::in_place() const {
    return impl_->in_place;
}
std::size_t ClSimulation::device_bytes() const {
    std::size_t bytes = impl_->held.bytes() + impl_->busy.bytes() + impl_->active.bytes();
    for (const auto& [name, buffer] : impl_->state_buffers()) bytes += buffer->bytes();
    return bytes;
}
bool ClSimulation::with_force() const {
    return impl_->plan.force;
}
const Scene& ClSimulation::scene() const {
    return impl_->scene;
}
const GridShape& ClSimulation::shape() const {
    return impl_->host.shape;
}
const SimulationPlan& ClSimulation::plan() const {
    return impl_->plan;
}
const ClDeviceInfo& ClSimulation::device() const {
    return impl_->context.device();
}
double ClSimulation::compile_seconds() const {
    return impl_->program.build_seconds();
}

lbm::SimulationStats ClSimulation::stats() const {
    Impl& m = *impl_;
    m.fetch();
    const GridShape& s = m.host.shape;
    lbm::SimulationStats out;
    out.step = m.step;
    double max_u2 = 0;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                const std::uint8_t type = m.host.flags[cell] & lbm::cell_type_mask;
                if (m.plan.free_surface) out.mass += double(m.host.excess[cell]);
                if (type == lbm::cell_gas) ++out.gas;
                if (!is_liquid(type)) continue;
                const double r = m.cell_rho(cell);
                const glm::dvec3 u = m.cell_velocity(cell, r);
                if (type == lbm::cell_fluid) {
                    ++out.fluid;
                    out.mass += r;
                } else {
                    ++out.interface;
                    out.mass += double(m.host.mass[cell]);
                }
                max_u2 = std::max(max_u2, u.x * u.x + u.y * u.y + u.z * u.z);
            }
    out.max_velocity = std::sqrt(max_u2);
    out.mass_drift = m.initial_mass > 0 ? (out.mass - m.initial_mass) / m.initial_mass : 0.0;
    out.clamped = m.clamped;
    return out;
}

Snapshot ClSimulation::snapshot() const {
    Impl& m = *impl_;
    m.fetch();
    const GridShape& s = m.host.shape;
    Snapshot snap;
    snap.nx = s.nx, snap.ny = s.ny, snap.nz = s.nz;
    const std::int64_t n = s.interior_cells();
    snap.fill.assign(n, 0.0f);
    snap.density.assign(n, 0.0f);
    snap.velocity.assign(n, {0.0f, 0.0f, 0.0f});
    snap.flags.assign(n, lbm::cell_gas);
    snap.flags_background = lbm::cell_gas;
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x) {
                const std::int64_t cell = s.index(x, y, z);
                const std::int64_t out = snap.index(x, y, z);
                const std::uint8_t type = m.host.flags[cell] & lbm::cell_type_mask;
                snap.flags[out] = type;
                if (!is_liquid(type)) continue;
                const double r = m.cell_rho(cell);
                const glm::dvec3 u = m.cell_velocity(cell, r);
                snap.density[out] = float(r);
                snap.velocity[out] = {float(u.x), float(u.y), float(u.z)};
                snap.fill[out] = m.plan.free_surface ? m.host.fill[cell] : 1.0f;
            }
    snap.step = m.step;
    snap.scene = m.scene.name;
    snap.precision = "float";
    snap.tau = m.scene.physics.tau;
    snap.gravity = {m.scene.physics.gravity.x, m.scene.physics.gravity.y,
                    m.scene.physics.gravity.z};
    snap.extra["backend"] = "opencl";
    snap.extra["opencl_device"] = m.context.device().device;
    return snap;
}

std::uint8_t ClSimulation::cell_type(int x, int y, int z) const {
    impl_->fetch_flags();
    return impl_->host.flags[impl_->host.shape.index(x, y, z)] & lbm::cell_type_mask;
}

double ClSimulation::density(int x, int y, int z) const {
    impl_->fetch();
    return impl_->cell_rho(impl_->host.shape.index(x, y, z));
}

glm::dvec3 ClSimulation::velocity(int x, int y, int z) const {
    impl_->fetch();
    const std::int64_t cell = impl_->host.shape.index(x, y, z);
    return impl_->cell_velocity(cell, impl_->cell_rho(cell));
}

double ClSimulation::fill(int x, int y, int z) const {
    Impl& m = *impl_;
    m.fetch();
    const std::int64_t cell = m.host.shape.index(x, y, z);
    if (m.plan.free_surface) return double(m.host.fill[cell]);
    return (m.host.flags[cell] & lbm::cell_type_mask) == lbm::cell_fluid ? 1.0 : 0.0;
}

double ClSimulation::distribution(int i, int x, int y, int z) const {
    Impl& m = *impl_;
    m.fetch();
    return double(m.host.f(i)[m.host.shape.index(x, y, z)]);
}

void ClSimulation::set_distribution(int i, int x, int y, int z, double value) {
    Impl& m = *impl_;
    m.fetch();
    m.host.distributions[std::size_t(i) * std::size_t(m.cells()) +
                         std::size_t(m.host.shape.index(x, y, z))] = float(value);
    m.host_written = true;
}

double ClSimulation::mass(int x, int y, int z) const {
    Impl& m = *impl_;
    m.fetch();
    const std::int64_t cell = m.host.shape.index(x, y, z);
    const std::uint8_t type = m.host.flags[cell] & lbm::cell_type_mask;
    if (type == lbm::cell_fluid) return m.cell_rho(cell);
    if (type == lbm::cell_interface) return double(m.host.mass[cell]);
    return 0.0;
}

std::vector<std::uint8_t> ClSimulation::cell_types() const {
    Impl& m = *impl_;
    m.fetch_flags();
    const GridShape& s = m.host.shape;
    std::vector<std::uint8_t> out;
    out.reserve(std::size_t(s.interior_cells()));
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x)
                out.push_back(m.host.flags[s.index(x, y, z)] & lbm::cell_type_mask);
    return out;
}

}  // namespace lbmtrace::gpu
