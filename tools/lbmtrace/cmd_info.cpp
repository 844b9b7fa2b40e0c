// `lbmtrace info`: how this binary was built, the threads it uses and the libraries it found.
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/version.h>
#include <CLI/Version.hpp>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "common/image_io.h"
#include "common/vdb_io.h"
#include "reference/render/embree_adapter.h"
#include "tools/lbmtrace/commands.h"
#ifdef LBMTRACE_WITH_OPENCL
#include "gpu/cl/opencl_adapter.h"
#endif
#ifdef LBMTRACE_WITH_GL
#include "gpu/gl/gl_adapter.h"
#endif

// tools/CMakeLists.txt passes these; the fallbacks keep a build without them honest.
#ifndef LBMTRACE_VERSION
#define LBMTRACE_VERSION "0.1.0"
#endif
#ifndef LBMTRACE_BUILD_TYPE
#ifdef NDEBUG
#define LBMTRACE_BUILD_TYPE "unknown (NDEBUG set)"
#else
#define LBMTRACE_BUILD_TYPE "unknown (assertions on)"
#endif
#endif

namespace lbmtrace::cli {

namespace {

std::string compiler() {
#if defined(__clang__)
    return fmt::format("Clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
    return fmt::format("GCC {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
    return "unknown";
#endif
}

/// The vector instruction sets the compiler was allowed to use (from -march).
std::vector<std::string> instruction_sets() {
    std::vector<std::string> sets;
#ifdef __SSE4_2__
    sets.emplace_back("SSE4.2");
#endif
#ifdef __AVX__
    sets.emplace_back("AVX");
#endif
#ifdef __AVX2__
    sets.emplace_back("AVX2");
#endif
#ifdef __FMA__
    sets.emplace_back("FMA");
#endif
#ifdef __AVX512F__
    sets.emplace_back("AVX-512F");
#endif
#ifdef __ARM_NEON
    sets.emplace_back("NEON");
#endif
    return sets;
}

std::string joined(const std::vector<std::string>& items, const char* separator) {
    std::string out;
    for (const auto& item : items) {
        if (!out.empty()) out += separator;
        out += item;
    }
    return out;
}

/// Runs a version query that may fail (a library that cannot start) without failing `info`.
template <typename Query>
std::pair<std::string, bool> guarded(Query query) {
    try {
        return {query(), true};
    } catch (const std::exception& e) {
        return {fmt::format("error: {}", e.what()), false};
    }
}

struct Library {
    std::string name, version;
};

nlohmann::json gather(const GlobalOptions& global) {
    nlohmann::json info;
    info["version"] = LBMTRACE_VERSION;

    nlohmann::json build;
    build["type"] = LBMTRACE_BUILD_TYPE;
    build["compiler"] = compiler();
    build["cxx_standard"] = __cplusplus;
#ifdef LBMTRACE_WITH_OPENCL
    build["opencl"] = true;
#else
    build["opencl"] = false;
#endif
#ifdef LBMTRACE_WITH_GL
    build["gl"] = true;
#else
    build["gl"] = false;
#endif
#ifdef LBMTRACE_NATIVE_ARCH
    build["native_arch"] = bool(LBMTRACE_NATIVE_ARCH);
#else
    build["native_arch"] = nullptr;  // not reported by the build
#endif
    build["instruction_sets"] = instruction_sets();
    info["build"] = build;

    nlohmann::json threads;
    threads["hardware"] = std::thread::hardware_concurrency();
    threads["tbb_default"] = tbb::info::default_concurrency();
    threads["requested"] = global.threads;
    threads["in_effect"] = std::uint64_t(
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    info["threads"] = threads;

    std::vector<Library> libraries;
    libraries.push_back(
        {"TBB", fmt::format("{} (runtime; interface {}, built with {})", TBB_runtime_version(),
                            TBB_runtime_interface_version(), TBB_VERSION_STRING)});
    libraries.push_back({"OpenVDB", guarded([] { return openvdb_version(); }).first});
    libraries.push_back({"OpenImageIO", guarded([] { return openimageio_version(); }).first});
    libraries.push_back({"Embree", guarded([] { return embree_version(); }).first});
    libraries.push_back({"fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000,
                                            FMT_VERSION / 100 % 100, FMT_VERSION % 100)});
    libraries.push_back(
        {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR,
                                      NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)});
    libraries.push_back({"CLI11", CLI11_VERSION});
    libraries.push_back({"GLM", fmt::format("{}.{}.{}.{}", GLM_VERSION_MAJOR, GLM_VERSION_MINOR,
                                            GLM_VERSION_PATCH, GLM_VERSION_REVISION)});
    nlohmann::json library_list = nlohmann::json::array();
    for (const auto& library : libraries) {
        library_list.push_back({{"name", library.name}, {"version", library.version}});
    }
    info["libraries"] = library_list;

    nlohmann::json opencl;
#ifdef LBMTRACE_WITH_OPENCL
    opencl["devices"] = nlohmann::json::array();
    try {
        for (const ClDeviceInfo& device : list_opencl_devices()) {
            opencl["devices"].push_back(
                {{"platform_index", device.platform_index},
                 {"device_index", device.device_index},
                 {"platform", device.platform},
                 {"vendor", device.vendor},
                 {"device", device.device},
                 {"version", device.version},
                 {"driver_version", device.driver_version},
                 {"type", device.type},
                 {"compute_units", device.compute_units},
                 {"global_memory", device.global_memory},
                 {"gl_sharing", device.has_extension("cl_khr_gl_sharing")}});
        }
    } catch (const std::exception& e) {
        opencl["error"] = e.what();
    }
#else
    opencl["error"] = "not built (LBMTRACE_OPENCL=OFF)";
#endif
    info["opencl"] = opencl;

    nlohmann::json gl;
#ifdef LBMTRACE_WITH_GL
    try {
        const GlContext context("");  // $LBMTRACE_GL_DEVICE, else the first that works
        const GlInfo& g = context.info();
        gl = {{"display", g.display},
              {"egl", g.egl_version},
              {"vendor", g.vendor},
              {"renderer", g.renderer},
              {"version", g.version},
              {"glsl_version", g.glsl_version},
              {"max_3d_texture_size", g.max_3d_texture_size},
              {"max_ssbo_bytes", g.max_ssbo_bytes},
              {"max_work_group_size", g.max_work_group_size},
              {"max_work_group_count", g.max_work_group_count},
              {"max_work_group_invocations", g.max_work_group_invocations},
              {"fp64", g.fp64},
              {"int64", g.int64}};
    } catch (const std::exception& e) {
        gl["error"] = e.what();
    }
#else
    gl["error"] = "not built (LBMTRACE_GL=OFF)";
#endif
    info["opengl"] = gl;
    return info;
}

void print_text(const nlohmann::json& info) {
    constexpr int width = 16;
    auto row = [&](const std::string& key, const std::string& value) {
        fmt::print("  {:<{}}{}\n", key, width, value);
    };
    auto on_off = [](const nlohmann::json& value) {
        return value.is_null() ? std::string("not reported") : value.get<bool>() ? "on" : "off";
    };

    const auto& build = info["build"];
    fmt::print("lbmtrace {}\n", info["version"].get<std::string>());
    row("build type", build["type"].get<std::string>());
    const long standard = build["cxx_standard"].get<long>();
    const std::string standard_name = standard > 202002L ? "C++23 or later"
                                      : standard >= 202002L
                                          ? "C++20"
                                          : fmt::format("__cplusplus {}", standard);
    row("compiler", fmt::format("{}, {}", build["compiler"].get<std::string>(), standard_name));
    const auto sets = build["instruction_sets"].get<std::vector<std::string>>();
    const bool native = build["native_arch"].is_boolean() && build["native_arch"].get<bool>();
    row("options", fmt::format("OpenCL {}, GL {}, native arch {}{}", on_off(build["opencl"]),
                               on_off(build["gl"]), on_off(build["native_arch"]),
                               native ? " (-march=native)" : ""));
    row("vector ISA", sets.empty() ? std::string("baseline only") : joined(sets, " "));

    const auto& threads = info["threads"];
    const int requested = threads["requested"].get<int>();
    fmt::print("threads\n");
    row("hardware", std::to_string(threads["hardware"].get<unsigned>()));
    row("TBB default", std::to_string(threads["tbb_default"].get<int>()));
    row("--threads", requested > 0 ? std::to_string(requested) : "0 (all)");
    row("in effect", std::to_string(threads["in_effect"].get<std::uint64_t>()));

    fmt::print("libraries\n");
    for (const auto& library : info["libraries"]) {
        row(library["name"].get<std::string>(), library["version"].get<std::string>());
    }

    fmt::print("OpenCL devices\n");
    const auto& opencl = info["opencl"];
    if (opencl.contains("error")) {
        row("error", opencl["error"].get<std::string>());
    } else if (opencl["devices"].empty()) {
        row("none found", "(no OpenCL platform; install pocl-opencl-icd for the CPU device)");
    } else {
        for (const auto& device : opencl["devices"]) {
            const double gib = double(device["global_memory"].get<std::uint64_t>()) /
                               double(std::uint64_t(1) << 30);
            row(fmt::format("{}.{}", device["platform_index"].get<int>(),
                            device["device_index"].get<int>()),
                fmt::format("{} / {} ({}, {} compute units, {:.1f} GiB, {}, {})",
                            device["platform"].get<std::string>(),
                            device["device"].get<std::string>(), device["type"].get<std::string>(),
                            device["compute_units"].get<unsigned>(), gib,
                            device["version"].get<std::string>(),
                            device["gl_sharing"].get<bool>() ? "cl_khr_gl_sharing"
                                                             : "no cl_khr_gl_sharing"));
        }
    }

    fmt::print("OpenGL\n");
    const auto& gl = info["opengl"];
    if (gl.contains("error")) {
        row("error", gl["error"].get<std::string>());
        return;
    }
    row("display",
        fmt::format("{} (EGL {})", gl["display"].get<std::string>(), gl["egl"].get<std::string>()));
    row("renderer",
        fmt::format("{} / {}", gl["vendor"].get<std::string>(), gl["renderer"].get<std::string>()));
    row("version", fmt::format("{}, GLSL {}", gl["version"].get<std::string>(),
                               gl["glsl_version"].get<std::string>()));
    const auto size = gl["max_work_group_size"].get<std::vector<int>>();
    const auto count = gl["max_work_group_count"].get<std::vector<int>>();
    row("limits",
        fmt::format("3D texture {}^3, storage buffer {} MiB, work group {} x {} x {} "
                    "({} invocations), groups {} x {} x {}",
                    gl["max_3d_texture_size"].get<int>(),
                    gl["max_ssbo_bytes"].get<std::int64_t>() >> 20, size[0], size[1], size[2],
                    gl["max_work_group_invocations"].get<int>(), count[0], count[1], count[2]));
    row("extensions", fmt::format("fp64 {}, int64 {}", gl["fp64"].get<bool>() ? "yes" : "no",
                                  gl["int64"].get<bool>() ? "yes" : "no"));
}

}  // namespace

void register_info(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
    auto* command =
        app.add_subcommand("info", "print build options, thread count and library versions");
    auto as_json = std::make_shared<bool>(false);
    command->add_flag("--json", *as_json, "print one JSON object instead of text");
    command->callback([&global, &action, as_json] {
        action = [&global, as_json] {
            const nlohmann::json info = gather(global);
            if (*as_json) {
                fmt::print("{}\n", info.dump(2));
            } else {
                print_text(info);
            }
            return 0;
        };
    });
}

}  // namespace lbmtrace::cli
