#pragma once
// What `report` measures of a frame against its truth frame, and the strip of images its page
// shows for it (report_page.h): shared by the simulated report (cmd_report.cpp) and the analytic
// one (report_analytic.cpp).
#include <filesystem>
#include <string>
#include <vector>

#include "tools/lbmtrace/commands.h"
#include "tools/lbmtrace/frame_render.h"
#include "tools/lbmtrace/render_backend.h"
#include "tools/lbmtrace/report_page.h"

namespace lbmtrace::cli {

struct Measured {
    double prepare_ms = 0, trace_ms = 0;
    double rmse = 0;
    double visible = 0;   ///< share of pixels with a channel over 0.05 off
    double disagree = 0;  ///< share of pixels whose first hit is liquid in one frame only
    /// Mean distance between the first hits, world units over `position_unit`, and mean angle
    /// between their normals (degrees), over pixels whose first hit is liquid in both frames.
    double position = 0, normal_deg = 0;

    double total_ms() const { return prepare_ms + trace_ms; }
    /// Adds w times `m` (for means over frames).
    void accumulate(const Measured& m, double w);
};

/// `frame`'s figures against `truth` (both rendered with first hits); times from `frame`.
Measured measure_against(const FrameResult& frame, const FrameResult& truth, double position_unit);

/// The liquid's extent in `truth`'s first hits, padded by `pad` pixels and made square within
/// the frame: the crop every strip of one frame shows. The whole frame when nothing hits liquid.
struct CropBox {
    int x = 0, y = 0, width = 0, height = 0;
};
CropBox liquid_crop(const FrameResult& truth, int width, int height, int pad);

/// Writes `dir`/`stem`_truth.png, _frame.png and _difference.png (the crop of each, the
/// difference false-coloured to `full_scale`) and returns their strip, captioned.
PageStrip write_strip(const std::filesystem::path& dir, const std::string& stem,
                      const std::string& title, const Image& truth, const std::string& truth_name,
                      const Image& frame, const std::string& frame_name, const CropBox& box,
                      double full_scale, const std::string& note);

/// Writes `dir`/scale.png (the false-colour scale) and returns its caption for `full_scale`.
PageImage write_scale(const std::filesystem::path& dir, double full_scale);

/// Runs tools/`script` (Debian's python3 with matplotlib) as `script CSV OUTPUT FORMAT` for
/// each output, its format its extension (png, svg); each written through a temporary renamed
/// over it only when the script succeeded. False (and a line on stderr) when it cannot.
bool plot_report(const std::string& script, const std::filesystem::path& csv,
                 const std::vector<std::filesystem::path>& outputs, bool quiet);

/// One configuration's frame on one backend (issue 13, "every backend on the same axes").
struct BackendRow {
    std::string configuration, backend, device;
    std::string unavailable;       ///< why the backend could not render it (empty: it did)
    double setup_ms = 0;           ///< reference: prepare; GPU: the renderer's set-up (compile,
                                   ///< upload, photon map)
    double frame_ms = 0;           ///< the frame's rays (median of the runs)
    double rmse = 0, visible = 0;  ///< against the configuration's truth
};

/// The backends a report compares: reference double and float, OpenCL and GL.
inline const std::vector<std::string> report_backends = {"reference double", "reference float",
                                                         "opencl", "gl"};

/// `settings`' frame of `snapshot` on each of `backends` (report_backends' names), `runs` times,
/// against `truth`. A GPU backend this build or machine lacks (InputError) gives a row saying
/// why, not an error; so does the viewspace method on a backend other than gl.
std::vector<BackendRow> backend_rows(const Scene& scene, const RenderSettings& settings,
                                     const Snapshot& snapshot, const Image& truth,
                                     const std::string& configuration,
                                     const std::vector<std::string>& backends, int runs,
                                     int threads);

/// backend_rows as CSV lines (scene first), as a page table and as Markdown.
std::string backend_csv_header();
std::string backend_csv(const std::string& scene, const std::vector<BackendRow>& rows);
PageTable backend_table(const std::string& caption, const std::vector<BackendRow>& rows);
/// The table as Markdown: its caption as a line above it unless `with_caption` is false; the
/// first `table.text_columns` columns left-aligned, the figures right-aligned.
std::string markdown(const PageTable& table, bool with_caption = true);

/// A file-name stem of a label: letters and digits kept, runs of anything else one '_'.
std::string slug(const std::string& label);

}  // namespace lbmtrace::cli
