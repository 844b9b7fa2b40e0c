#include "tools/lbmtrace/report_page.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "common/atomic_file.h"

namespace lbmtrace::cli {

namespace {

std::string escape(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

/// A file name as an attribute: relative, so percent-encode only what would break it.
std::string href(const std::string& file) {
    std::string out;
    for (const unsigned char c : file) {
        if (std::isalnum(c) || c == '.' || c == '_' || c == '-' || c == '/')
            out += char(c);
        else
            out += fmt::format("%{:02X}", int(c));
    }
    return out;
}

/// The false-colour ramp in display values: black, blue, red, yellow, white at 0, 1/4, 1/2,
/// 3/4 and 1.
std::array<float, 3> ramp(double v) {
    static constexpr std::array<std::array<float, 3>, 5> stops = {{{0.0f, 0.0f, 0.0f},
                                                                   {0.1f, 0.2f, 1.0f},
                                                                   {0.95f, 0.1f, 0.1f},
                                                                   {1.0f, 0.9f, 0.1f},
                                                                   {1.0f, 1.0f, 1.0f}}};
    v = std::clamp(v, 0.0, 1.0) * 4.0;
    const int i = std::min(int(v), 3);
    const float f = float(v - i);
    std::array<float, 3> c{};
    for (int k = 0; k < 3; ++k)
        c[std::size_t(k)] = stops[std::size_t(i)][std::size_t(k)] * (1 - f) +
                            stops[std::size_t(i + 1)][std::size_t(k)] * f;
    return c;
}

void put(Image& image, int x, int y, const std::array<float, 3>& display) {
    for (int c = 0; c < 3; ++c)
        image.pixels[std::size_t(image.index(x, y, c))] = srgb_to_linear(display[std::size_t(c)]);
}

Image rgb(int width, int height) {
    Image image;
    image.width = width;
    image.height = height;
    image.channels = 3;
    image.pixels.assign(std::size_t(width) * std::size_t(height) * 3, 0.0f);
    return image;
}

}  // namespace

std::string page_html(const ReportPage& page) {
    std::string h = fmt::format(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n"
        "<style>\nbody {{ font-family: sans-serif; margin: 1.5em; max-width: 80em; }}\n"
        "table {{ border-collapse: collapse; margin: 1em 0; }}\n"
        "td, th {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }}\n"
        "td:first-child, th:first-child {{ text-align: left; }}\n"
        "tr.failed td {{ background: #fdd; }}\n"
        "figure {{ display: inline-block; margin: 0.3em; text-align: center; }}\n"
        "figure img.frame {{ width: 256px; image-rendering: pixelated; }}\n"
        "img.plot {{ max-width: 100%; }}\n"
        "figcaption {{ font-size: 85%; }}\n.note {{ font-family: monospace; font-size: 85%; }}\n"
        "</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(page.title), escape(page.title));
    for (const std::string& p : page.paragraphs) h += fmt::format("<p>{}</p>\n", escape(p));
    if (!page.downloads.empty()) {
        h += "<p>Files:";
        for (const PageImage& d : page.downloads)
            h += fmt::format(" <a href=\"{}\">{}</a>", href(d.file), escape(d.caption));
        h += "</p>\n";
    }
    for (const PageImage& plot : page.plots) {
        h += fmt::format(
            "<figure><img class=\"plot\" src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption>"
            "</figure>\n",
            href(plot.file), escape(plot.caption), escape(plot.caption));
    }
    for (const PageTable& table : page.tables) {
        h += fmt::format("<table>\n<caption>{}</caption>\n<tr>", escape(table.caption));
        for (const std::string& c : table.header) h += fmt::format("<th>{}</th>", escape(c));
        h += "</tr>\n";
        for (std::size_t r = 0; r < table.rows.size(); ++r) {
            const bool failed = r < table.failed.size() && table.failed[r];
            h += failed ? "<tr class=\"failed\">" : "<tr>";
            for (const std::string& c : table.rows[r]) h += fmt::format("<td>{}</td>", escape(c));
            h += "</tr>\n";
        }
        h += "</table>\n";
    }
    for (const PageStrip& strip : page.strips) {
        h += fmt::format("<section>\n<h2>{}</h2>\n", escape(strip.title));
        for (const PageImage& image : strip.images) {
            h += fmt::format(
                "<figure><img class=\"frame\" src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption>"
                "</figure>\n",
                href(image.file), escape(image.caption), escape(image.caption));
        }
        if (!strip.note.empty()) h += fmt::format("<p class=\"note\">{}</p>\n", escape(strip.note));
        h += "</section>\n";
    }
    h += "</body>\n</html>\n";
    return h;
}

void write_page(const std::filesystem::path& dir, const ReportPage& page) {
    write_file_atomically(dir / "index.html", page_html(page));
}

Image crop(const Image& image, int x, int y, int width, int height) {
    x = std::clamp(x, 0, image.width);
    y = std::clamp(y, 0, image.height);
    width = std::clamp(width, 0, image.width - x);
    height = std::clamp(height, 0, image.height - y);
    Image out;
    out.width = width;
    out.height = height;
    out.channels = image.channels;
    out.pixels.resize(std::size_t(width) * std::size_t(height) * std::size_t(image.channels));
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i)
            for (int c = 0; c < image.channels; ++c)
                out.pixels[std::size_t(out.index(i, j, c))] =
                    image.pixels[std::size_t(image.index(x + i, y + j, c))];
    return out;
}

Image false_colour_difference(const Image& a, const Image& b, double full_scale) {
    if (a.width != b.width || a.height != b.height || a.channels != b.channels) {
        throw std::invalid_argument(
            fmt::format("false_colour_difference: {}x{}x{} against {}x{}x{}", a.width, a.height,
                        a.channels, b.width, b.height, b.channels));
    }
    if (!(full_scale > 0)) throw std::invalid_argument("false_colour_difference: scale <= 0");
    Image out = rgb(a.width, a.height);
    const int colour_channels = std::min(a.channels, 3);
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            double d = 0;
            bool nan = false;
            for (int c = 0; c < colour_channels; ++c) {
                const double e = std::abs(double(a.pixels[std::size_t(a.index(x, y, c))]) -
                                          double(b.pixels[std::size_t(b.index(x, y, c))]));
                if (std::isnan(e)) nan = true;
                d = std::max(d, e);
            }
            put(out, x, y, nan ? std::array<float, 3>{1.0f, 0.0f, 1.0f} : ramp(d / full_scale));
        }
    }
    return out;
}

Image colour_scale(int width, int height) {
    Image out = rgb(width, height);
    for (int x = 0; x < width; ++x)
        for (int y = 0; y < height; ++y) put(out, x, y, ramp((x + 0.5) / width));
    return out;
}

Image mark_pixels(Image image, const std::vector<std::pair<int, int>>& pixels, int radius,
                  const std::array<float, 3>& colour) {
    for (const auto& [px, py] : pixels) {
        for (int d = -radius; d <= radius; ++d) {
            for (const auto& [x, y] :
                 {std::pair{px + d, py - radius}, std::pair{px + d, py + radius},
                  std::pair{px - radius, py + d}, std::pair{px + radius, py + d}}) {
                if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
                for (int c = 0; c < std::min(image.channels, 3); ++c)
                    image.pixels[std::size_t(image.index(x, y, c))] =
                        srgb_to_linear(colour[std::size_t(c)]);
            }
        }
    }
    return image;
}

}  // namespace lbmtrace::cli
