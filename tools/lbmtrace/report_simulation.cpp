// The simulation report. Each case is run on each backend at each resolution, timed (wall time
// of the steps, to the end of the device's work), and its error taken against an answer that
// does not come from the LBM:
//   poiseuille   force-driven channel, TRT at magic 1/4 (at 3/16 bounce-back is exact), tau 0.8,
//                u_max 0.02; relative L2 error of u_x against the parabola after 2.33 h^2 / nu
//                steps (the slowest transient down to 1e-10). Widths 8 s.
//   poiseuille_exact  the same at magic 3/16, where the scheme reproduces the parabola exactly:
//                the error left is the precision's (and the transient's 1e-10), so float's
//                floor shows.
//   shear_wave   u_x = U sin(k y) decaying as exp(-nu k^2 t), BGK tau 0.8; |nu_fit / nu - 1| of
//                the viscosity fitted over one e-folding time. Length 16 s. The distributions
//                are set directly (set_distribution, on every backend).
//   lid_cavity   Re 100, BGK, lid 0.1, quasi-2D; max |u_x / U - Ghia| on the vertical centre line
//                (Ghia, Ghia and Shin 1982). The double run goes to a steady state (1e-8 over 500
//                steps); float and OpenCL run the same number of steps. Side 16 s.
//   dam_break    the golden dam break rescaled to 30 s cells along x (the column a = 6 s wide):
//                max |Z / Z_exp - 1| of the surge front at Martin and Moyce's (1952) four times.
// The observed order of convergence is the least-squares slope of log error against log
// resolution, where the error falls by a fifth or more with every refinement; the table says
// where a float backend departs from double (their errors differ by more than double's own):
// from there float's rounding, not the scheme, sets its error.
#include "tools/lbmtrace/report_simulation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/lattice.h"
#include "common/scene.h"
#include "common/timing.h"
#include "reference/lbm/collision.h"
#include "reference/lbm/simulation.h"
#include "tools/lbmtrace/render_backend.h"
#include "tools/lbmtrace/report_measure.h"
#include "tools/lbmtrace/report_page.h"
#include "tools/lbmtrace/validation_data.h"
#if LBMTRACE_WITH_OPENCL
#include "gpu/cl/lbm_simulation.h"
#endif

namespace lbmtrace::cli {

namespace {

namespace fs = std::filesystem;

struct Result {
    std::string case_name, backend, device;
    int resolution = 0;
    std::int64_t steps = 0;
    double seconds = 0, error = 0;
    std::string unavailable;
    double mlups() const {
        return seconds > 0 ? double(cells) * double(steps) / seconds / 1e6 : 0.0;
    }
    std::int64_t cells = 0;
};

/// Runs `body(sim)` on a simulation of `scene` for `backend`; the device's name in `device`.
template <class Body>
void with_simulation(const std::string& backend, const Scene& scene, std::string& device,
                     Body&& body) {
    lbm::SimulationOptions options;
    if (backend == "reference double") {
        lbm::Simulation<double> sim(scene, options);
        device = "CPU";
        body(sim);
    } else if (backend == "reference float") {
        lbm::Simulation<float> sim(scene, options);
        device = "CPU";
        body(sim);
    } else {
#if LBMTRACE_WITH_OPENCL
        gpu::ClSimulation sim(scene, options, "");
        device = sim.device().device;
        body(sim);
#else
        throw_no_opencl();
#endif
    }
}

/// Advances `sim` by `steps` and returns the wall seconds, to the end of the device's work.
template <class Sim>
double timed_advance(Sim& sim, std::int64_t steps) {
    Stopwatch watch;
    sim.advance(int(steps));
    if constexpr (requires { sim.finish(); }) sim.finish();
    return watch.seconds();
}

Scene channel(int nx, int ny, int nz, BoundaryType faces) {
    Scene s;
    s.name = "validation";
    s.cells = {nx, ny, nz};
    for (auto& f : s.faces) f.type = faces;
    Shape liquid;
    liquid.kind = Shape::Kind::box;
    liquid.min = glm::dvec3(-1.0);
    liquid.max = glm::dvec3(nx + 1.0, ny + 1.0, nz + 1.0);
    s.liquid.push_back(liquid);
    s.physics.collision = CollisionModel::bgk;
    s.physics.tau = 1.0;
    return s;
}

double relative_l2(const std::vector<double>& a, const std::vector<double>& b) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        num += (a[i] - b[i]) * (a[i] - b[i]);
        den += b[i] * b[i];
    }
    return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

void poiseuille(Result& r, int h, double magic) {
    Scene scene = channel(1, h, 1, BoundaryType::periodic);
    scene.faces[2].type = scene.faces[3].type = BoundaryType::wall;
    scene.physics.collision = CollisionModel::trt;
    scene.physics.tau = 0.8;
    scene.physics.trt_magic = magic;
    const double nu = (scene.physics.tau - 0.5) / 3.0, u_max = 0.02;
    const double g = 8.0 * nu * u_max / (double(h) * h);
    scene.physics.gravity = {g, 0.0, 0.0};
    r.steps = std::int64_t(
        std::ceil(std::log(1e10) / (std::numbers::pi * std::numbers::pi) * h * h / nu));
    r.cells = h;
    with_simulation(r.backend, scene, r.device, [&](auto& sim) {
        r.seconds = timed_advance(sim, r.steps);
        std::vector<double> u(static_cast<std::size_t>(h)), exact(static_cast<std::size_t>(h));
        for (int j = 0; j < h; ++j) {
            u[std::size_t(j)] = sim.velocity(0, j, 0).x;
            const double y = j + 0.5;
            exact[std::size_t(j)] = g / (2.0 * nu) * y * (h - y);
        }
        r.error = relative_l2(u, exact);
    });
}

/// Least-squares slope of y against x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
    const double n = double(x.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

void shear_wave(Result& r, int length) {
    Scene scene = channel(1, length, 1, BoundaryType::periodic);
    scene.physics.tau = 0.8;
    const double nu = (scene.physics.tau - 0.5) / 3.0, k = 2.0 * std::numbers::pi / length;
    const int transient = 100, every = 10;
    const int window = int(std::ceil(1.0 / (nu * k * k) / every)) * every;
    r.cells = length;
    r.steps = transient + window;
    with_simulation(r.backend, scene, r.device, [&](auto& sim) {
        for (int j = 0; j < length; ++j) {
            const double ux = 1e-3 * std::sin(k * (j + 0.5));
            for (int i = 0; i < d3q19::q; ++i)
                sim.set_distribution(i, 0, j, 0,
                                     lbm::equilibrium_deviation<double>(i, 1.0, ux, 0.0, 0.0));
        }
        const auto amplitude = [&] {
            double a = 0;
            for (int j = 0; j < length; ++j) a += sim.velocity(0, j, 0).x * std::sin(k * (j + 0.5));
            return 2.0 * a / length;
        };
        r.seconds = timed_advance(sim, transient);
        std::vector<double> t, log_a;
        for (int s = 0; s <= window; s += every) {
            t.push_back(s);
            log_a.push_back(std::log(amplitude()));
            if (s < window) r.seconds += timed_advance(sim, every);
        }
        r.error = std::abs(-slope(t, log_a) / (k * k) / nu - 1.0);
    });
}

void lid_cavity(Result& r, int n, std::map<int, std::int64_t>& steady_steps) {
    Scene scene = channel(n, n, 1, BoundaryType::wall);
    scene.faces[4].type = scene.faces[5].type = BoundaryType::periodic;
    scene.faces[3].type = BoundaryType::moving_wall;
    const double lid = 0.1;
    scene.faces[3].velocity = {lid, 0.0, 0.0};
    scene.physics.tau = 3.0 * lid * n / 100.0 + 0.5;
    r.cells = std::int64_t(n) * n;
    with_simulation(r.backend, scene, r.device, [&](auto& sim) {
        const auto field = [&] {
            std::vector<double> u;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const glm::dvec3 v = sim.velocity(x, y, 0);
                    u.push_back(v.x);
                    u.push_back(v.y);
                }
            return u;
        };
        if (!steady_steps.count(n)) {
            // Double first: to a steady state, whose step count the others run.
            std::vector<double> previous = field();
            while (r.steps < 200000) {
                r.seconds += timed_advance(sim, 500);
                r.steps += 500;
                std::vector<double> now = field();
                const double change = relative_l2(now, previous);
                previous = std::move(now);
                if (change < 1e-8) break;
            }
            steady_steps[n] = r.steps;
        } else {
            r.steps = steady_steps[n];
            r.seconds = timed_advance(sim, r.steps);
        }
        std::vector<double> centre;
        for (int j = 0; j < n; ++j)
            centre.push_back(0.5 * (sim.velocity(n / 2 - 1, j, 0).x + sim.velocity(n / 2, j, 0).x) /
                             lid);
        double worst = 0;
        for (std::size_t p = 0; p < validation_data::ghia_y.size(); ++p)
            worst = std::max(worst, std::abs(validation_data::centre_line_at(
                                                 centre, validation_data::ghia_y[p]) -
                                             validation_data::ghia_u[p]));
        r.error = worst;
    });
}

void dam_break(Result& r, int cells) {
    const Scene base = load_scene(fs::path(LBMTRACE_SOURCE_DIR) / "golden/dam_break/scene.json");
    const Scene scene = rescale(base, cells);
    const double a = scene.liquid.at(0).max.x;
    const double T_per_step = std::sqrt(2.0 * -scene.physics.gravity.y / a);
    r.cells = std::int64_t(scene.cells.x) * scene.cells.y * scene.cells.z;
    with_simulation(r.backend, scene, r.device, [&](auto& sim) {
        const auto front = [&] {
            const int nx = scene.cells.x;
            int last = -1;
            for (int x = 0; x < nx; ++x)
                if (sim.fill(x, 0, 0) >= 0.5) last = x;
            if (last < 0) return 0.0;
            double f = last + 0.5;
            if (last + 1 < nx) {
                const double f0 = sim.fill(last, 0, 0), f1 = sim.fill(last + 1, 0, 0);
                f += (f0 - 0.5) / (f0 - f1);
            }
            return f;
        };
        double worst = 0;
        for (const auto& p : validation_data::martin_moyce) {
            const std::int64_t step = std::int64_t(std::lround(p.T / T_per_step));
            r.seconds += timed_advance(sim, step - r.steps);
            r.steps = step;
            worst = std::max(worst, std::abs(front() / a / p.Z - 1.0));
        }
        r.error = worst;
    });
}

struct Case {
    std::string name, measure;
    int base;  ///< the resolution at scale 1
};

const std::vector<Case> cases = {
    {"poiseuille", "relative L2 error of u_x against the parabola", 8},
    {"poiseuille_exact",
     "the same at TRT magic 3/16, where bounce-back is exact: what is left is rounding", 8},
    {"shear_wave", "|nu_fit / nu - 1|", 16},
    {"lid_cavity", "max |u_x / U - Ghia| on the centre line", 16},
    {"dam_break", "max |Z / Z_exp - 1| of the surge front", 30},
};

}  // namespace

int run_simulation_report(const SimulationReportOptions& o, const GlobalOptions& g) {
    std::vector<int> scales = o.scales.empty() ? std::vector<int>{1, 2, 4, 8} : o.scales;
    for (const int s : scales)
        if (s < 1 || s > 16) throw InputError(fmt::format("--scales {}: each must be 1 to 16", s));
    std::vector<std::string> backends = o.backends;
    if (backends.empty()) backends = {"reference double", "reference float", "opencl"};
    for (const std::string& b : backends) {
        if (b != "reference double" && b != "reference float" && b != "opencl")
            throw InputError(fmt::format(
                "--backends {}: the simulation report runs 'reference double', 'reference "
                "float' and opencl",
                b));
    }
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec)
        throw InputError(fmt::format("--out {}: cannot create ({})", o.out.string(), ec.message()));

    std::vector<Result> results;
    std::map<int, std::int64_t> steady_steps;
    // Double first for each case: the cavity's float and OpenCL runs take its step count.
    std::vector<std::string> order = backends;
    std::stable_partition(order.begin(), order.end(),
                          [](const std::string& b) { return b == "reference double"; });
    for (const Case& c : cases) {
        if (c.name == "lid_cavity" &&
            std::find(order.begin(), order.end(), "reference double") == order.end())
            order.insert(order.begin(), "reference double");
        for (const std::string& backend : order) {
            for (const int s : scales) {
                Result r;
                std::vector<double> seconds;
                for (int run = 0; run < o.runs && r.unavailable.empty(); ++run) {
                    Result one;
                    one.case_name = c.name;
                    one.backend = backend;
                    one.resolution = c.base * s;
                    try {
                        if (c.name == "poiseuille") poiseuille(one, one.resolution, 0.25);
                        if (c.name == "poiseuille_exact")
                            poiseuille(one, one.resolution, 3.0 / 16.0);
                        if (c.name == "shear_wave") shear_wave(one, one.resolution);
                        if (c.name == "lid_cavity") lid_cavity(one, one.resolution, steady_steps);
                        if (c.name == "dam_break") dam_break(one, one.resolution);
                    } catch (const std::exception& e) {
                        // No device, or a run that went unstable: the row says so.
                        one.unavailable = e.what();
                    }
                    if (run == 0) r = one;
                    seconds.push_back(one.seconds);
                    if (!one.unavailable.empty()) r.unavailable = one.unavailable;
                }
                r.seconds = median(seconds);
                if (!g.quiet) {
                    if (r.unavailable.empty())
                        fmt::print("{} {} {}: {} steps, {:.2f} s ({:.1f} MLUPs), error {:.3e}\n",
                                   c.name, backend, r.resolution, r.steps, r.seconds, r.mlups(),
                                   r.error);
                    else
                        fmt::print("{} {} {}: unavailable ({})\n", c.name, backend, r.resolution,
                                   r.unavailable);
                }
                results.push_back(r);
            }
        }
        if (c.name == "lid_cavity") order = backends;
    }

    std::string csv =
        "case,backend,device,resolution,cells,steps,seconds,mlups,error,unavailable\n";
    for (const Result& r : results) {
        csv += r.unavailable.empty() ? fmt::format("{},{},{},{},{},{},{:.4f},{:.2f},{:.6g},\n",
                                                   r.case_name, r.backend, r.device, r.resolution,
                                                   r.cells, r.steps, r.seconds, r.mlups(), r.error)
                                     : fmt::format("{},{},,{},,,,,,{}\n", r.case_name, r.backend,
                                                   r.resolution, r.unavailable);
    }
    ReportPage page;
    page.title = "lbmtrace report: the simulation's error against run time";
    const std::string intro = fmt::format(
        "Each validation case with an independent answer, on each backend, at resolutions {}x "
        "its base; times are the wall time of the steps on {} threads (OpenCL: to the end of "
        "the device's work), medians of {} runs. The observed order is the slope of log error "
        "against log "
        "resolution where the error falls.",
        [&] {
            std::string t;
            for (const int s : scales) t += (t.empty() ? "" : ", ") + std::to_string(s);
            return t;
        }(),
        g.threads > 0 ? std::to_string(g.threads) : std::string("all"), o.runs);
    std::string md = fmt::format("# {}\n\n{}\n\n", page.title, intro);
    std::map<std::pair<std::string, int>, double> double_error;
    for (const Result& r : results)
        if (r.backend == "reference double" && r.unavailable.empty())
            double_error[{r.case_name, r.resolution}] = r.error;
    for (const Case& c : cases) {
        PageTable t;
        t.header = {"backend", "device", "resolution", "steps", "seconds", "MLUPs", "error"};
        std::vector<std::string> orders;
        for (const std::string& backend : backends) {
            std::vector<double> log_n, log_e;
            double previous = 0;
            std::string stall;
            bool falls = true;  ///< every refinement lowered the error by at least 1/5
            for (const Result& r : results) {
                if (r.case_name != c.name || r.backend != backend) continue;
                if (!r.unavailable.empty()) {
                    t.rows.push_back({backend, "unavailable: " + r.unavailable,
                                      std::to_string(r.resolution), "", "", "", ""});
                    continue;
                }
                t.rows.push_back({backend, r.device, std::to_string(r.resolution),
                                  std::to_string(r.steps), fmt::format("{:.2f}", r.seconds),
                                  fmt::format("{:.1f}", r.mlups()),
                                  fmt::format("{:.3e}", r.error)});
                // Where a float backend's error leaves double's by more than double's own: its
                // rounding, not the scheme, decides the error from there.
                if (const auto d = double_error.find({c.name, r.resolution});
                    backend != "reference double" && stall.empty() && d != double_error.end() &&
                    std::abs(r.error - d->second) > d->second)
                    stall = fmt::format("departs from double at {} cells", r.resolution);
                if (previous > 0 && r.error > 0.8 * previous) falls = false;
                previous = r.error;
                if (r.error > 0) {
                    log_n.push_back(std::log(double(r.resolution)));
                    log_e.push_back(std::log(r.error));
                }
            }
            if (log_n.size() >= 2) {
                orders.push_back(
                    (falls ? fmt::format("{}: observed order {:.2f}", backend, -slope(log_n, log_e))
                           : fmt::format("{}: no order (the error does not fall with every "
                                         "refinement)",
                                         backend)) +
                    (stall.empty() ? "" : ", " + stall));
            }
        }
        std::string order_text;
        for (const std::string& s : orders) order_text += (order_text.empty() ? "" : "; ") + s;
        t.caption =
            fmt::format("{}: {} (base {} cells). {}", c.name, c.measure, c.base, order_text);
        md += "### " + c.name + "\n\n" + markdown(t);
        page.tables.push_back(std::move(t));
    }
    write_file_atomically(o.out / "report.csv", csv);
    write_file_atomically(o.out / "report.md", md);
    const bool plotted = plot_report("plot_simulation_report.py", o.out / "report.csv",
                                     {o.out / "report.png", o.out / "report.svg"}, g.quiet);
    page.paragraphs = {intro};
    page.downloads = {{"report.csv", "report.csv"}, {"report.md", "report.md"}};
    if (plotted) {
        page.plots.push_back({"report.png", "error against wall time and against resolution"});
        page.downloads.push_back({"report.svg", "report.svg (the plot, vector)"});
    }
    write_page(o.out, page);
    if (!g.quiet) fmt::print("{}report: {}\n", md, (o.out / "index.html").string());
    return 0;
}

}  // namespace lbmtrace::cli
