#pragma once
// The surface-method options that render and ray share (--method, --cast-step,
// --cast-bisection, --mesh-refine), checked as the scene's render.tracer fields are.
#include <optional>
#include <string>

#include "common/render_settings.h"

namespace lbmtrace::cli {

/// Overrides `tracer` with the options given; InputError naming the flag and value for a value
/// out of range, or for a cast option with another method (or a mesh option likewise).
void apply_method_options(TracerSettings& tracer, const std::string& method,
                          std::optional<double> cast_step, std::optional<int> cast_bisection,
                          std::optional<int> mesh_refine);

/// For --method analytic: InputError unless the frame is the scene's step 0 (`at_step_zero`),
/// on the reference backend, of a scene with liquid shapes and no obstacles (the errors name
/// the scene file and field).
void check_analytic(const Scene& scene, bool at_step_zero, const std::string& backend);

/// For --method viewspace: InputError unless the backend is gl (the method exists in GLSL only;
/// the GL renderer itself refuses more than one sample per pixel).
void check_viewspace(const std::string& backend);

/// "trace", "cast step 0.25, 4 bisections", "mesh refine 2".
std::string method_text(const TracerSettings& tracer);

}  // namespace lbmtrace::cli
