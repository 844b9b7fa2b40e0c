#include "tools/lbmtrace/report_measure.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/image_compare.h"
#include "common/timing.h"
#include "tools/lbmtrace/render_input.h"

namespace lbmtrace::cli {

void Measured::accumulate(const Measured& m, double w) {
    prepare_ms += w * m.prepare_ms;
    trace_ms += w * m.trace_ms;
    rmse += w * m.rmse;
    visible += w * m.visible;
    disagree += w * m.disagree;
    position += w * m.position;
    normal_deg += w * m.normal_deg;
}

Measured measure_against(const FrameResult& frame, const FrameResult& truth, double position_unit) {
    Measured m;
    m.prepare_ms = frame.prepare_seconds * 1e3;
    m.trace_ms = frame.trace_seconds * 1e3;
    const ImageComparison c = compare_images(frame.image, truth.image);
    m.rmse = c.rms_error;
    m.visible = c.visible_fraction;
    std::int64_t disagree = 0, both = 0;
    double angle = 0, distance = 0;
    for (std::size_t i = 0; i < frame.first_hits.size() && i < truth.first_hits.size(); ++i) {
        const Hit& a = frame.first_hits[i];
        const Hit& b = truth.first_hits[i];
        const bool liquid = a.kind == HitKind::liquid;
        const bool truth_liquid = b.kind == HitKind::liquid;
        if (liquid != truth_liquid) ++disagree;
        if (!liquid || !truth_liquid) continue;
        ++both;
        const double cosine = std::clamp(glm::dot(a.normal, b.normal), -1.0, 1.0);
        angle += std::acos(cosine) * 180.0 / std::numbers::pi;
        distance += glm::length(a.position - b.position) / position_unit;
    }
    m.disagree =
        frame.first_hits.empty() ? 0.0 : double(disagree) / double(frame.first_hits.size());
    m.normal_deg = both ? angle / double(both) : 0.0;
    m.position = both ? distance / double(both) : 0.0;
    return m;
}

CropBox liquid_crop(const FrameResult& truth, int width, int height, int pad) {
    int x0 = width, y0 = height, x1 = -1, y1 = -1;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
            if (i >= truth.first_hits.size() || truth.first_hits[i].kind != HitKind::liquid)
                continue;
            x0 = std::min(x0, x);
            y0 = std::min(y0, y);
            x1 = std::max(x1, x);
            y1 = std::max(y1, y);
        }
    }
    if (x1 < 0) return {0, 0, width, height};
    const int side = std::min(std::max(x1 - x0, y1 - y0) + 1 + 2 * pad, std::min(width, height));
    const int cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    CropBox box;
    box.width = box.height = side;
    box.x = std::clamp(cx - side / 2, 0, width - side);
    box.y = std::clamp(cy - side / 2, 0, height - side);
    return box;
}

PageStrip write_strip(const std::filesystem::path& dir, const std::string& stem,
                      const std::string& title, const Image& truth, const std::string& truth_name,
                      const Image& frame, const std::string& frame_name, const CropBox& box,
                      double full_scale, const std::string& note) {
    const Image a = crop(truth, box.x, box.y, box.width, box.height);
    const Image b = crop(frame, box.x, box.y, box.width, box.height);
    const std::string files[3] = {stem + "_truth.png", stem + "_frame.png",
                                  stem + "_difference.png"};
    write_image(dir / files[0], a);
    write_image(dir / files[1], b);
    write_image(dir / files[2], false_colour_difference(b, a, full_scale));
    PageStrip strip;
    strip.title = title;
    strip.images = {{files[0], truth_name},
                    {files[1], frame_name},
                    {files[2], fmt::format("|difference|, white at {} (scale.png)", full_scale)}};
    strip.note = fmt::format("crop x {}..{}, y {}..{} of the frame. {}", box.x,
                             box.x + box.width - 1, box.y, box.y + box.height - 1, note);
    return strip;
}

PageImage write_scale(const std::filesystem::path& dir, double full_scale) {
    write_image(dir / "scale.png", colour_scale(256, 16));
    return {"scale.png",
            fmt::format(
                "difference colour scale: black 0, blue {:g}, red {:g}, yellow {:g}, white {:g} "
                "and above (largest channel difference, linear)",
                full_scale / 4, full_scale / 2, 3 * full_scale / 4, full_scale)};
}

bool plot_report(const std::string& script, const std::filesystem::path& csv,
                 const std::vector<std::filesystem::path>& outputs, bool quiet) {
    const std::filesystem::path path =
        std::filesystem::path(LBMTRACE_SOURCE_DIR) / "tools" / script;
    const char* python =
        std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    struct PlotFailed {
        std::string command;
        int status;
    };
    try {
        for (const std::filesystem::path& output : outputs) {
            write_atomically(output, [&](const std::filesystem::path& temporary) {
                const std::string command =
                    fmt::format("{} '{}' '{}' '{}' {}", python, path.string(), csv.string(),
                                temporary.string(), output.extension().string().substr(1));
                const int status = std::system(command.c_str());
                if (status != 0) throw PlotFailed{command, status};
            });
        }
    } catch (const PlotFailed& failed) {
        if (!quiet) {
            fmt::print(stderr,
                       "report: the plot needs python3-matplotlib (`{}` exited {}); CSV, table "
                       "and page are written\n",
                       failed.command, failed.status);
        }
        return false;
    }
    return true;
}

std::vector<BackendRow> backend_rows(const Scene& scene, const RenderSettings& settings,
                                     const Snapshot& snapshot, const Image& truth,
                                     const std::string& configuration,
                                     const std::vector<std::string>& backends, int runs,
                                     int threads) {
    std::vector<BackendRow> rows;
    for (const std::string& backend : backends) {
        BackendRow row;
        row.configuration = configuration;
        row.backend = backend;
        Image image;
        if (settings.tracer.method == SurfaceMethod::viewspace && backend != "gl") {
            row.unavailable = "the view-space method is the GL port's only";
            rows.push_back(row);
            continue;
        }
        try {
            if (backend == "reference double" || backend == "reference float") {
                const FrameResult f = render_frame(
                    scene, settings, snapshot, scene.name,
                    backend == "reference float" ? Precision::single : Precision::dual, {runs});
                row.device = threads > 0 ? fmt::format("CPU, {} threads", threads)
                                         : std::string("CPU, all threads");
                row.setup_ms = f.prepare_seconds * 1e3;
                row.frame_ms = f.trace_seconds * 1e3;
                image = f.image;
            } else {
                std::vector<float> values;
                if (settings.needs_liquid_tracing())
                    values = liquid_volume<float>(scene, settings, snapshot, scene.name).values();
                GpuFrame f = render_gpu_frame(backend, settings, values, "", runs);
                row.device = f.device;
                row.setup_ms = f.setup_seconds * 1e3;
                row.frame_ms = median(f.run_seconds) * 1e3;
                image = std::move(f.image);
            }
        } catch (const InputError& e) {
            row.unavailable = e.what();
            rows.push_back(row);
            continue;
        }
        const ImageComparison c = compare_images(image, truth);
        row.rmse = c.rms_error;
        row.visible = c.visible_fraction;
        rows.push_back(row);
    }
    return rows;
}

std::string backend_csv_header() {
    return "scene,configuration,backend,device,setup_ms,frame_ms,rmse,over_0_05,unavailable\n";
}

std::string backend_csv(const std::string& scene, const std::vector<BackendRow>& rows) {
    const auto field = [](std::string text) {
        for (char& c : text)
            if (c == ',' || c == '\n' || c == '"') c = ';';
        return text;
    };
    std::string out;
    for (const BackendRow& r : rows) {
        out += r.unavailable.empty()
                   ? fmt::format("{},{},{},{},{:.3f},{:.3f},{:.6g},{:.6g},\n", scene,
                                 field(r.configuration), r.backend, field(r.device), r.setup_ms,
                                 r.frame_ms, r.rmse, r.visible)
                   : fmt::format("{},{},{},,,,,,{}\n", scene, field(r.configuration), r.backend,
                                 field(r.unavailable));
    }
    return out;
}

PageTable backend_table(const std::string& caption, const std::vector<BackendRow>& rows) {
    PageTable t;
    t.caption = caption;
    t.header = {"configuration", "backend", "device", "setup ms", "frame ms", "RMSE", "over 0.05"};
    t.text_columns = 3;
    for (const BackendRow& r : rows) {
        if (!r.unavailable.empty()) {
            t.rows.push_back(
                {r.configuration, r.backend, "unavailable: " + r.unavailable, "", "", "", ""});
            continue;
        }
        t.rows.push_back({r.configuration, r.backend, r.device, fmt::format("{:.1f}", r.setup_ms),
                          fmt::format("{:.1f}", r.frame_ms), fmt::format("{:.4f}", r.rmse),
                          fmt::format("{:.3f}%", 100 * r.visible)});
    }
    return t;
}

std::string markdown(const PageTable& table, bool with_caption) {
    std::string md = with_caption ? table.caption + ".\n\n|" : std::string("|");
    for (const std::string& h : table.header) md += " " + h + " |";
    md += "\n|";
    for (std::size_t i = 0; i < table.header.size(); ++i)
        md += int(i) < table.text_columns ? "---|" : "---:|";
    md += "\n";
    for (const auto& row : table.rows) {
        md += "|";
        for (const std::string& c : row) md += " " + c + " |";
        md += "\n";
    }
    return md + (with_caption ? "\n" : "");
}

std::string slug(const std::string& label) {
    std::string out;
    for (const unsigned char c : label) {
        if (std::isalnum(c))
            out += char(std::tolower(c));
        else if (!out.empty() && out.back() != '_')
            out += '_';
    }
    while (!out.empty() && out.back() == '_') out.pop_back();
    return out;
}

}  // namespace lbmtrace::cli
