#include "tools/lbmtrace/render_method.h"

#include <cmath>

#include <fmt/format.h>

#include "common/errors.h"

namespace lbmtrace::cli {

void apply_method_options(TracerSettings& tracer, const std::string& method,
                          std::optional<double> cast_step, std::optional<int> cast_bisection,
                          std::optional<int> mesh_refine) {
    if (method == "trace") tracer.method = SurfaceMethod::trace;
    if (method == "cast") tracer.method = SurfaceMethod::cast;
    if (method == "mesh") tracer.method = SurfaceMethod::mesh;
    if (method == "analytic") tracer.method = SurfaceMethod::analytic;
    if (method == "viewspace") tracer.method = SurfaceMethod::viewspace;
    if (cast_step) {
        if (!(std::isfinite(*cast_step) && *cast_step > 0 && *cast_step <= 4)) {
            throw InputError(
                fmt::format("--cast-step {}: must be a step in cells in (0, 4]", *cast_step));
        }
        tracer.cast_step = *cast_step;
    }
    if (cast_bisection) {
        if (*cast_bisection < 0 || *cast_bisection > 32) {
            throw InputError(fmt::format("--cast-bisection {}: must be 0 to 32", *cast_bisection));
        }
        tracer.cast_bisection = *cast_bisection;
    }
    if (mesh_refine) {
        if (*mesh_refine != 1 && *mesh_refine != 2 && *mesh_refine != 4) {
            throw InputError(fmt::format("--mesh-refine {}: must be 1, 2 or 4", *mesh_refine));
        }
        tracer.mesh_refine = *mesh_refine;
    }
    if ((cast_step || cast_bisection) && tracer.method != SurfaceMethod::cast) {
        throw InputError(
            fmt::format("--cast-step/--cast-bisection: only with --method cast (the "
                        "method is {})",
                        surface_method_name(tracer.method)));
    }
    if (mesh_refine && tracer.method != SurfaceMethod::mesh) {
        throw InputError(fmt::format("--mesh-refine: only with --method mesh (the method is {})",
                                     surface_method_name(tracer.method)));
    }
}

void check_analytic(const Scene& scene, bool at_step_zero, const std::string& backend) {
    const std::string source = scene.file.empty() ? scene.name : scene.file.string();
    if (!at_step_zero) {
        throw InputError(fmt::format(
            "--method analytic: {} describes its liquid by shapes at step 0 only; give --step 0 "
            "(not --volume or --grid)",
            source));
    }
    if (backend != "reference") {
        throw InputError(
            fmt::format("--method analytic: the reference's only (the truth the ports are measured "
                        "against); --backend is {}",
                        backend));
    }
    if (scene.liquid.empty()) {
        throw InputError(fmt::format(
            "--method analytic: {}: /liquid is empty; there is no shape to render", source));
    }
    if (!scene.obstacles.empty()) {
        throw InputError(fmt::format(
            "--method analytic: {}: /obstacles has {} shapes; obstacle cells are voxels, not an "
            "analytic liquid boundary",
            source, scene.obstacles.size()));
    }
}

void check_viewspace(const std::string& backend) {
    if (backend != "gl") {
        throw InputError(fmt::format(
            "--method viewspace: the GL port's only (the paper's 2.5D approximation has no "
            "reference counterpart; it is measured against trace); --backend is {}, give "
            "--backend gl",
            backend));
    }
}

std::string method_text(const TracerSettings& tracer) {
    switch (tracer.method) {
        case SurfaceMethod::trace:
            return "trace";
        case SurfaceMethod::cast:
            return tracer.cast_bisection ? fmt::format("cast step {}, {} bisections",
                                                       tracer.cast_step, tracer.cast_bisection)
                                         : fmt::format("cast step {}", tracer.cast_step);
        case SurfaceMethod::mesh:
            return fmt::format("mesh refine {}", tracer.mesh_refine);
        case SurfaceMethod::analytic:
            return "analytic";
        case SurfaceMethod::viewspace:
            return "viewspace";
    }
    return "?";
}

}  // namespace lbmtrace::cli
