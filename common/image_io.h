#pragma once
// The one OpenImageIO adapter: linear float images in, EXR or PNG out by extension.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace lbmtrace {

/// Linear pixel values, row-major, top row first, channels interleaved (1: Y, 2: YA, 3: RGB,
/// 4: RGBA; alpha is straight, not premultiplied).
struct Image {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;

    std::int64_t index(int x, int y, int channel) const {
        return (std::int64_t(y) * width + x) * channels + channel;
    }
};

/// How write_image stores an EXR; PNG has no options (8-bit sRGB).
struct ImageWriteOptions {
    bool exr_half = false;                ///< half floats instead of 32-bit floats
    std::string exr_compression = "zip";  ///< OpenEXR compression: "zip", "piz", "none", ...
};

/// Writes `image` atomically to `path`, the format chosen by the extension: .exr (linear float
/// or half) or .png (8-bit, sRGB-encoded, clamped to [0, 1], rounded to nearest; alpha stays
/// linear). A malformed image is std::invalid_argument; anything else, including another
/// extension, is InputError naming the file.
void write_image(const std::filesystem::path& path, const Image& image,
                 const ImageWriteOptions& options = {});

/// Reads any image OpenImageIO can read (first subimage) as linear floats: 8- and 16-bit
/// images in sRGB (PNG, JPEG) are decoded to linear, alpha excepted. InputError naming the file
/// on failure, and for an image of more values than the largest frame lbmtrace renders
/// (max_image_size^2 pixels of 4 channels), refused before its pixels are allocated.
Image read_image(const std::filesystem::path& path);

/// What OpenImageIO's ImageBufAlgo::compare measures between two images of one size and channel
/// count, over every channel value d = |a - b|. OpenImageIO's treatment of non-finite values is
/// kept as it is: NaN matches NaN and Inf matches Inf; the first non-finite mismatch sets
/// max_error to +inf and its place but is left out of the sums and counts.
struct PixelComparison {
    double mean_error = 0.0;  ///< sum of d over all values / (pixels * channels)
    double rms_error = 0.0;   ///< sqrt(sum of d^2 / (pixels * channels))
    double psnr = 0.0;  ///< 20 log10(peak / rms_error), peak = max(1, largest value); inf if equal
    double max_error = 0.0;  ///< the largest d, the first one found in row-major order
    int max_x = 0, max_y = 0, max_channel = 0;  ///< where max_error is
    std::int64_t warn_count = 0;                ///< pixels with some d > warn_threshold
    std::int64_t fail_count = 0;                ///< pixels with some d > fail_threshold
};

/// Runs ImageBufAlgo::compare on two images. Sizes and channel counts must match and the pixel
/// vectors must hold them (std::invalid_argument otherwise; callers check and name their files).
PixelComparison compare_pixels(const Image& a, const Image& b, float fail_threshold,
                               float warn_threshold);

/// The sRGB transfer function (IEC 61966-2-1) and its inverse, on [0, 1].
float linear_to_srgb(float linear);
float srgb_to_linear(float encoded);

/// The OpenImageIO library version at run time, e.g. "2.4.7".
std::string openimageio_version();

}  // namespace lbmtrace
