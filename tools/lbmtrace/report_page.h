#pragma once
// Static HTML pages of figures (issue 13, "looking, not reading"): `report`'s index.html and
// `golden --check --report`'s page. A page is one self-contained file beside its images: every
// link and image is a relative file name in the same folder, nothing is fetched and no script
// runs, so the folder works offline wherever it is copied. Also the images such a page shows: a
// crop of a frame and the false-coloured difference of two frames with its colour scale.
#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "common/image_io.h"

namespace lbmtrace::cli {

struct PageImage {
    std::string file;     ///< a file name in the page's folder
    std::string caption;  ///< shown under it
};

/// One row of images shown side by side (reference | method | difference).
struct PageStrip {
    std::string title;
    std::vector<PageImage> images;
    std::string note;  ///< a line under the strip (figures, a command to run)
};

struct PageTable {
    std::string caption;
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    /// Rows whose first cell is marked so (a failed frame): drawn in the failure colour.
    std::vector<bool> failed;
    int text_columns = 2;  ///< leading columns of text (the rest are figures), for Markdown
};

struct ReportPage {
    std::string title;
    std::vector<std::string> paragraphs;  ///< plain text, escaped
    std::vector<PageImage> plots;         ///< each shown full width
    std::vector<PageImage> downloads;     ///< files linked by name (CSV, SVG, the table)
    std::vector<PageTable> tables;
    std::vector<PageStrip> strips;
};

/// The page as HTML, every text escaped.
std::string page_html(const ReportPage& page);
/// Writes `dir`/index.html atomically.
void write_page(const std::filesystem::path& dir, const ReportPage& page);

/// The region [x, x + width) x [y, y + height) of `image` (clamped to it).
Image crop(const Image& image, int x, int y, int width, int height);
/// The largest channel difference |a - b| of each pixel, false-coloured on the scale below:
/// 0 black, then blue, red, yellow, and white at `full_scale` and above; NaN magenta. The
/// colours are display (sRGB) values, stored linear so that a PNG shows them as they are.
/// std::invalid_argument unless a and b have one size and channel count, and full_scale > 0.
Image false_colour_difference(const Image& a, const Image& b, double full_scale);
/// The colour scale itself: `width` x `height`, 0 on the left to full scale on the right.
Image colour_scale(int width, int height);
/// `image` with a square outline of `radius` pixels in `colour` (display values) around each
/// of the given pixels, for marking the worst pixels.
Image mark_pixels(Image image, const std::vector<std::pair<int, int>>& pixels, int radius,
                  const std::array<float, 3>& colour);

}  // namespace lbmtrace::cli
