#pragma once
// The one dispatch point for the simulation backends: the CLI names a backend, this maps it to
// the CPU reference (float or double) or the OpenCL port (float).
#include <string>
#include <utility>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/scene.h"
#include "reference/lbm/simulation.h"
#if LBMTRACE_WITH_OPENCL
#include "gpu/cl/lbm_simulation.h"
#endif

namespace lbmtrace::cli {

/// The InputError of a build without OpenCL asked for it (render_backend.cpp; render_backend.h
/// declares it too, for the render commands).
[[noreturn]] void throw_no_opencl();

/// What the simulation commands accept for --backend.
inline const char* const lbm_backend_names[] = {"reference", "opencl"};

/// Builds the simulation `backend` names and hands it to body(sim), returning what body returns.
template <class Body>
int with_lbm_backend(const std::string& backend, const std::string& precision,
                     const std::string& device, const Scene& scene,
                     const lbm::SimulationOptions& options, Body&& body) {
    if (backend == "opencl") {
        if (precision != "float")
            throw InputError(fmt::format(
                "--precision {}: the OpenCL backend runs in float only (use --backend reference "
                "for double)",
                precision));
#if LBMTRACE_WITH_OPENCL
        gpu::ClSimulation sim(scene, options, device);
        return std::forward<Body>(body)(sim);
#else
        throw_no_opencl();
#endif
    }
    if (backend != "reference")
        throw InputError(fmt::format("--backend {}: expected reference or opencl", backend));
    if (!device.empty())
        throw InputError("--device " + device + ": only the opencl backend takes a device");
    if (precision == "double") {
        lbm::Simulation<double> sim(scene, options);
        return std::forward<Body>(body)(sim);
    }
    lbm::Simulation<float> sim(scene, options);
    return std::forward<Body>(body)(sim);
}

}  // namespace lbmtrace::cli
