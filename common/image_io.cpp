#include "common/image_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/render_settings.h"  // max_image_size

namespace lbmtrace {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t max_image_values = std::int64_t(max_image_size) * max_image_size * 4;

std::string lower_extension(const fs::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return extension;
}

bool has_alpha(int channels) {
    return channels == 2 || channels == 4;
}

std::string oiio_error(const OIIO::ImageOutput* out) {
    std::string message = out ? out->geterror() : std::string();
    if (message.empty()) message = OIIO::geterror();
    return message.empty() ? "unknown OpenImageIO error" : message;
}

std::string oiio_error(const OIIO::ImageInput* in) {
    std::string message = in ? in->geterror() : std::string();
    if (message.empty()) message = OIIO::geterror();
    return message.empty() ? "unknown OpenImageIO error" : message;
}

/// Writes one file in the format its (temporary) name's extension selects.
void write_with_oiio(const fs::path& temporary, const fs::path& target, const OIIO::ImageSpec& spec,
                     OIIO::TypeDesc data_type, const void* data) {
    auto out = OIIO::ImageOutput::create(temporary.string());
    if (!out) {
        throw InputError(
            fmt::format("{}: cannot write image: {}", target.string(), oiio_error(out.get())));
    }
    if (!out->open(temporary.string(), spec) || !out->write_image(data_type, data) ||
        !out->close()) {
        throw InputError(
            fmt::format("{}: cannot write image: {}", target.string(), oiio_error(out.get())));
    }
}

// ---------------------------------------------------------------------------------------------
// Header walks. A file's header is read piecewise (a valid file's pixels can be gigabytes, its
// header is small) and checked before OpenImageIO opens the file, so that a length claiming more
// than the file holds is refused before a library allocates or reads it.

/// Random access to a file's bytes; a read past the end returns what there is.
class FileBytes {
  public:
    /// `open()` is false where the file cannot be sized or opened: OpenImageIO reports that.
    explicit FileBytes(const fs::path& path) : file_(path, std::ios::binary) {
        std::error_code error;
        size_ = fs::file_size(path, error);
        open_ = !error && bool(file_);
    }
    bool open() const { return open_; }
    std::uint64_t size() const { return size_; }
    std::uint64_t left(std::uint64_t at) const { return size_ - std::min(at, size_); }
    std::string at(std::uint64_t offset, std::size_t count) {
        std::string bytes(std::size_t(std::min<std::uint64_t>(count, left(offset))), '\0');
        file_.clear();
        file_.seekg(std::streamoff(offset));
        file_.read(bytes.data(), std::streamsize(bytes.size()));
        return bytes;
    }
    /// Four bytes as a little-endian (EXR) or big-endian (PNG) unsigned number, 0 past the end.
    std::uint32_t uint32_at(std::uint64_t offset, bool big_endian) {
        const std::string bytes = at(offset, 4);
        std::uint32_t v = 0;
        for (std::size_t n = 0; n < bytes.size(); ++n) {
            const std::uint32_t byte = std::uint8_t(bytes[n]);
            v |= big_endian ? byte << (8 * (3 - n)) : byte << (8 * n);
        }
        return v;
    }

  private:
    std::ifstream file_;
    std::uint64_t size_ = 0;
    bool open_ = false;
};

// ---------------------------------------------------------------------------------------------
// EXR header. OpenEXR 3.1 trusts an attribute's size: a 626-byte file whose attribute claimed
// 1.7 GB kept OpenImageIO's reader busy for seconds (9 s under ASan) before it failed. The
// header is walked here before OpenImageIO opens the file; OpenEXR's own checks do the rest.

constexpr std::uint32_t exr_magic = 20000630;
constexpr std::uint32_t exr_tiled_flag = 0x200, exr_long_names_flag = 0x400,
                        exr_multipart_flag = 0x1000;

/// Scanlines per chunk of each OpenEXR compression (none, rle, zips, zip, piz, pxr24, b44,
/// b44a, dwaa, dwab): the line offset table has one entry per chunk.
int exr_lines_per_chunk(std::uint8_t compression) {
    constexpr int lines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
    return compression < std::size(lines) ? lines[compression] : 1;
}

/// The bytes OpenEXR 3.1 reads for an attribute of a fixed-size type, whatever size the file
/// claims for it; -1 for the other types. A file whose claimed size differs would put OpenEXR's
/// reading of the header out of step with the sizes (and with this walk): after a 'box2i' of
/// 39 bytes it read the next attribute from the middle of the value, and a string there
/// claimed 509 MB.
int exr_fixed_size(const std::string& type) {
    static const std::pair<const char*, int> sizes[] = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
    for (const auto& [name, bytes] : sizes)
        if (type == name) return bytes;
    return -1;
}

/// InputError unless every attribute of `path`'s EXR header(s) fits the file, the data window
/// holds at most `max_pixels` pixels and the offset table (8 bytes a chunk) fits after the
/// header. Files without EXR's magic number are left to OpenImageIO.
void check_exr_header(const fs::path& path, std::int64_t max_pixels) {
    FileBytes file(path);
    if (!file.open()) return;  // OpenImageIO reports what cannot be opened
    const std::uint64_t size = file.size();
    auto bytes_at = [&](std::uint64_t at, std::size_t count) { return file.at(at, count); };
    auto int32_at = [&](std::uint64_t at) { return std::int32_t(file.uint32_at(at, false)); };
    if (size < 8 || std::uint32_t(int32_at(0)) != exr_magic) return;
    auto corrupt = [&](std::uint64_t at, const std::string& what) {
        throw InputError(
            fmt::format("{}: is a corrupt EXR file: {} at byte {} (the file has {} "
                        "bytes)",
                        path.string(), what, at, size));
    };
    const auto flags = std::uint32_t(int32_at(4));
    const std::size_t max_name = (flags & exr_long_names_flag) ? 255 : 31;
    std::uint64_t at = 8;
    // Reads a NUL-terminated name of at most max_name characters at `pos`, and moves past it.
    auto name_at = [&](std::uint64_t& pos, const std::string& what) {
        std::string name = bytes_at(pos, max_name + 1);
        const std::size_t length = name.find('\0');
        if (length == std::string::npos) {
            corrupt(pos,
                    fmt::format("{} is not a string of at most {} characters", what, max_name));
        }
        name.resize(length);
        pos += length + 1;
        return name;
    };
    std::int64_t chunks = 0;
    for (int part = 0;; ++part) {
        if (at >= size) corrupt(at, fmt::format("header {} is cut short", part));
        if (bytes_at(at, 1)[0] == '\0') {  // an empty header ends a multipart file's list
            if (part > 0) {
                ++at;
                break;
            }
            corrupt(at, "the header has no attributes");
        }
        std::int64_t pixels = 0, lines_per_chunk = 1, chunk_count = -1, tile_width = 0,
                     tile_height = 0, width = 0, height = 0;
        bool tiled = (flags & exr_tiled_flag) != 0;
        while (at < size && bytes_at(at, 1)[0] != '\0') {
            const std::string name = name_at(at, "an attribute name");
            const std::string type = name_at(at, fmt::format("attribute '{}''s type", name));
            if (size - at < 4) corrupt(at, fmt::format("attribute '{}' has no size", name));
            const std::int32_t value_size = int32_at(at);
            at += 4;
            if (value_size < 0 || std::uint64_t(value_size) > size - at) {
                corrupt(at, fmt::format("attribute '{}' (type '{}') claims {} bytes, {} are left",
                                        name, type, value_size, size - at));
            }
            // OpenEXR reads these types without the claimed size: it must be the one it reads.
            if (const int fixed = exr_fixed_size(type); fixed >= 0 && value_size != fixed) {
                corrupt(at, fmt::format("attribute '{}' (type '{}') claims {} bytes, where a "
                                        "{} has {}",
                                        name, type, value_size, type, fixed));
            }
            const std::uint64_t value_end = at + std::uint64_t(value_size);
            if (type == "chlist") {
                // Channels until an empty name, each a name and 16 bytes: OpenEXR reads them
                // so, whatever the size says.
                std::uint64_t c = at;
                while (c < value_end && bytes_at(c, 1)[0] != '\0') {
                    const std::uint64_t start = c;
                    const std::string channel = name_at(c, fmt::format("a channel of '{}'", name));
                    if (c > value_end || value_end - c < 16) {
                        corrupt(start, fmt::format("channel list '{}' runs past its {} bytes", name,
                                                   value_size));
                    }
                    // OpenImageIO 2.4 aborts (an assertion) on a pixel type other than uint,
                    // half and float.
                    const std::int32_t pixel_type = int32_at(c);
                    if (pixel_type < 0 || pixel_type > 2) {
                        corrupt(start, fmt::format("channel '{}' has pixel type {}; expected 0 "
                                                   "(uint), 1 (half) or 2 (float)",
                                                   channel, pixel_type));
                    }
                    c += 16;
                }
                if (c + 1 != value_end) {
                    corrupt(c, fmt::format("channel list '{}' ends at byte {}, its size says {}",
                                           name, c + 1, value_end));
                }
            } else if (type == "stringvector") {
                // Strings of an int32 length each: OpenEXR allocates each length it reads.
                for (std::uint64_t c = at; c < value_end;) {
                    const std::int32_t length = value_end - c < 4 ? -1 : int32_at(c);
                    if (length < 0 || std::uint64_t(length) > value_end - c - 4) {
                        corrupt(c, fmt::format("string vector '{}' holds a string of {} bytes "
                                               "past its {} bytes",
                                               name, length, value_size));
                    }
                    c += 4 + std::uint64_t(length);
                }
            } else if (type == "preview") {
                // Width and height, then 4 bytes a pixel: OpenEXR allocates what they say.
                const std::uint64_t w = value_size < 8 ? 0 : file.uint32_at(at, false),
                                    h = value_size < 8 ? 0 : file.uint32_at(at + 4, false);
                if (value_size < 8 || w > (1u << 30) || h > (1u << 30) ||
                    8 + 4 * w * h != std::uint64_t(value_size)) {
                    corrupt(at, fmt::format("preview '{}' of {} x {} pixels does not fill its "
                                            "{} bytes",
                                            name, w, h, value_size));
                }
            }
            if (name == "dataWindow" && type == "box2i" && value_size == 16) {
                const std::int64_t x_min = int32_at(at), y_min = int32_at(at + 4),
                                   x_max = int32_at(at + 8), y_max = int32_at(at + 12);
                width = x_max - x_min + 1;
                height = y_max - y_min + 1;
                pixels = width * height;
                if (width <= 0 || height <= 0 || pixels > max_pixels) {
                    corrupt(at, fmt::format("dataWindow ({}, {})..({}, {}) is {} x {} pixels; "
                                            "expected 1 to {} pixels",
                                            x_min, y_min, x_max, y_max, width, height, max_pixels));
                }
                // OpenEXR sizes its decompression buffers by the width times the lines of a
                // chunk (32 for piz): a 4128773 x 1 window in a 671-byte file made it allocate
                // 8.4 GB. No frame lbmtrace renders is wider or taller than max_image_size.
                if (width > max_image_size || height > max_image_size) {
                    corrupt(at,
                            fmt::format("dataWindow ({}, {})..({}, {}) is {} x {} pixels; "
                                        "expected at most {} a side",
                                        x_min, y_min, x_max, y_max, width, height, max_image_size));
                }
            } else if (name == "compression" && type == "compression" && value_size == 1) {
                lines_per_chunk = exr_lines_per_chunk(std::uint8_t(bytes_at(at, 1)[0]));
            } else if (name == "chunkCount" && type == "int" && value_size == 4) {
                chunk_count = int32_at(at);
            } else if (name == "tiles" && type == "tiledesc" && value_size == 9) {
                tile_width = std::uint32_t(int32_at(at));
                tile_height = std::uint32_t(int32_at(at + 4));
                // OpenEXR allocates a whole tile's pixels per tile buffer: a 1830-byte file whose
                // 64 x 48 image claimed 64 x 1441856 tiles made it allocate and free 1.1 GB
                // (over 20 s under the fuzzer). A tile may exceed its image, not an image's size.
                if (tile_width > max_image_size || tile_height > max_image_size ||
                    tile_width * tile_height > max_pixels) {
                    corrupt(at, fmt::format("tiles are {} x {} pixels; expected at most {} a "
                                            "side and {} pixels",
                                            tile_width, tile_height, max_image_size, max_pixels));
                }
            } else if (name == "type" && type == "string") {
                tiled = bytes_at(at, std::size_t(value_size)) == "tiledimage";
            }
            at += std::uint64_t(value_size);
        }
        if (at >= size) corrupt(at, fmt::format("header {} is cut short", part));
        ++at;  // the header's closing NUL
        if (pixels == 0) corrupt(at, fmt::format("header {} has no dataWindow", part));
        // The chunk count a part declares, or at least the chunks of its first level.
        if (chunk_count < -1) corrupt(at, fmt::format("chunkCount {} is negative", chunk_count));
        if (chunk_count < 0) {
            chunk_count = tiled && tile_width > 0 && tile_height > 0
                              ? ((width + tile_width - 1) / tile_width) *
                                    ((height + tile_height - 1) / tile_height)
                              : (height + lines_per_chunk - 1) / lines_per_chunk;
        }
        chunks += chunk_count;
        if (!(flags & exr_multipart_flag)) break;
    }
    if (std::uint64_t(chunks) > (size - std::min(at, size)) / 8) {
        corrupt(at, fmt::format("its headers claim {} chunks, more than the {} bytes after them "
                                "can index (8 bytes a chunk)",
                                chunks, size - std::min(at, size)));
    }
}

// ---------------------------------------------------------------------------------------------
// PNG chunks. libpng (as Debian builds it) allocates a text chunk's claimed length, up to 2^31 - 1
// bytes, before reading it: a 361-byte PNG whose tEXt chunk claimed 1869636974 bytes made it
// allocate 1.87 GB while OpenImageIO opened the file. The chunks are walked here first.

constexpr char png_signature[] = "\x89PNG\r\n\x1a\n";
/// A compressed ancillary chunk (zTXt, iTXt, iCCP) inflates up to about 1032 times its size
/// (deflate's limit) in libpng's memory: this bound keeps that under 300 MB.
constexpr std::uint32_t png_max_compressed_chunk = 256 * 1024;

/// InputError unless every chunk of `path`'s PNG up to IEND (or the end of the file) has a type
/// of four letters and a length within PNG's 2^31 - 1 and the bytes left, and no compressed
/// ancillary chunk is over png_max_compressed_chunk bytes. Files without PNG's signature are left
/// to OpenImageIO.
void check_png_chunks(const fs::path& path) {
    FileBytes file(path);
    if (!file.open() || file.at(0, 8) != std::string_view(png_signature, 8)) return;
    auto corrupt = [&](std::uint64_t at, const std::string& what) {
        throw InputError(
            fmt::format("{}: is a corrupt PNG file: {} at byte {} (the file has {} "
                        "bytes)",
                        path.string(), what, at, file.size()));
    };
    for (std::uint64_t at = 8; file.left(at) > 0;) {
        if (file.left(at) < 12) {
            corrupt(at, fmt::format("a chunk is cut short ({} bytes left, 12 at least)",
                                    file.left(at)));
        }
        const std::uint32_t length = file.uint32_at(at, true);
        const std::string type = file.at(at + 4, 4);
        const bool letters = std::all_of(type.begin(), type.end(), [](char c) {
            return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
        });
        if (!letters) corrupt(at + 4, "a chunk's type is not four letters");
        if (length > 0x7fffffffu || length > file.left(at) - 12) {
            corrupt(at, fmt::format("chunk {} claims {} bytes, {} are left", type, length,
                                    file.left(at) - 12));
        }
        if ((type == "zTXt" || type == "iTXt" || type == "iCCP") &&
            length > png_max_compressed_chunk) {
            corrupt(at, fmt::format("compressed chunk {} holds {} bytes; expected at most {}", type,
                                    length, png_max_compressed_chunk));
        }
        if (type == "IEND") return;
        at += 12 + std::uint64_t(length);
    }
}

}  // namespace

float linear_to_srgb(float linear) {
    if (linear <= 0.0031308f) return 12.92f * linear;
    return 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

float srgb_to_linear(float encoded) {
    if (encoded <= 0.04045f) return encoded / 12.92f;
    return std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

void write_image(const fs::path& path, const Image& image, const ImageWriteOptions& options) {
    if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4) {
        throw std::invalid_argument(
            fmt::format("write_image {}: size {} x {} x {} channels is not a valid image",
                        path.string(), image.width, image.height, image.channels));
    }
    const std::int64_t count = std::int64_t(image.width) * image.height * image.channels;
    if (std::int64_t(image.pixels.size()) != count) {
        throw std::invalid_argument(fmt::format(
            "write_image {}: {} pixel values, expected {} x {} x {} = {}", path.string(),
            image.pixels.size(), image.width, image.height, image.channels, count));
    }

    const std::string extension = lower_extension(path);
    if (extension == ".exr") {
        OIIO::ImageSpec spec(image.width, image.height, image.channels,
                             options.exr_half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
        spec.attribute("compression", options.exr_compression);
        spec.attribute("oiio:ColorSpace", "Linear");
        if (has_alpha(image.channels)) spec.attribute("oiio:UnassociatedAlpha", 1);
        write_atomically(path, [&](const fs::path& temporary) {
            write_with_oiio(temporary, path, spec, OIIO::TypeDesc::FLOAT, image.pixels.data());
        });
    } else if (extension == ".png") {
        // Encode here rather than in OpenImageIO so that clamping and rounding are ours.
        std::vector<std::uint8_t> bytes(static_cast<std::size_t>(count));
        const int alpha = has_alpha(image.channels) ? image.channels - 1 : -1;
        for (std::int64_t n = 0; n < count; ++n) {
            float v = image.pixels[n];
            v = std::isnan(v) ? 0.0f : std::clamp(v, 0.0f, 1.0f);
            if (int(n % image.channels) != alpha) v = linear_to_srgb(v);
            bytes[n] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
        }
        OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
        spec.attribute("oiio:ColorSpace", "sRGB");
        if (alpha >= 0) spec.attribute("oiio:UnassociatedAlpha", 1);
        write_atomically(path, [&](const fs::path& temporary) {
            write_with_oiio(temporary, path, spec, OIIO::TypeDesc::UINT8, bytes.data());
        });
    } else {
        throw InputError(fmt::format("{}: unsupported image extension '{}' (use .exr or .png)",
                                     path.string(), path.extension().string()));
    }
}

Image read_image(const fs::path& path) {
    std::error_code error;
    if (!fs::exists(path, error)) throw InputError(fmt::format("{}: no such file", path.string()));
    check_exr_header(path, max_image_values);
    check_png_chunks(path);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // keep straight alpha as stored
    auto in = OIIO::ImageInput::open(path.string(), &config);
    if (!in) {
        throw InputError(
            fmt::format("{}: cannot be read as an image: {}", path.string(), oiio_error(in.get())));
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.depth > 1) {
        throw InputError(fmt::format("{}: is a volume image (depth {}), expected a 2D image",
                                     path.string(), spec.depth));
    }
    // The header's size is allocated before any pixel is read: a few bytes can claim
    // gigabytes. Anything past the largest frame lbmtrace renders (RGBA) is refused first.
    const std::int64_t values = std::int64_t(spec.width) * spec.height * spec.nchannels;
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || values > max_image_values) {
        throw InputError(
            fmt::format("{}: is {} x {} pixels with {} channels; expected at most "
                        "{} values ({} x {} pixels of 4 channels)",
                        path.string(), spec.width, spec.height, spec.nchannels, max_image_values,
                        max_image_size, max_image_size));
    }
    Image image;
    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.nchannels;
    image.pixels.resize(std::size_t(image.width) * image.height * image.channels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
        throw InputError(
            fmt::format("{}: cannot read its pixels: {}", path.string(), oiio_error(in.get())));
    }

    // Integer images are display-encoded unless they say they are linear.
    const bool integer = spec.format.basetype != OIIO::TypeDesc::FLOAT &&
                         spec.format.basetype != OIIO::TypeDesc::HALF &&
                         spec.format.basetype != OIIO::TypeDesc::DOUBLE;
    std::string colour_space = spec.get_string_attribute("oiio:ColorSpace");
    std::transform(colour_space.begin(), colour_space.end(), colour_space.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    const bool linear = !integer || colour_space.find("linear") != std::string::npos;
    if (!linear) {
        const float gamma = spec.get_float_attribute("oiio:Gamma", 0.0f);
        const bool use_gamma = colour_space.rfind("gamma", 0) == 0 && gamma > 0.0f;
        const int alpha = spec.alpha_channel;
        for (std::size_t n = 0; n < image.pixels.size(); ++n) {
            if (int(n % image.channels) == alpha) continue;
            float& v = image.pixels[n];
            v = use_gamma ? std::pow(v, gamma) : srgb_to_linear(v);
        }
    }
    return image;
}

PixelComparison compare_pixels(const Image& a, const Image& b, float fail_threshold,
                               float warn_threshold) {
    auto well_formed = [](const Image& image) {
        return image.width > 0 && image.height > 0 && image.channels > 0 &&
               std::int64_t(image.pixels.size()) ==
                   std::int64_t(image.width) * image.height * image.channels;
    };
    if (!well_formed(a) || !well_formed(b) || a.width != b.width || a.height != b.height ||
        a.channels != b.channels) {
        throw std::invalid_argument(fmt::format(
            "compare_pixels: {} x {} x {} ({} values) against {} x {} x {} ({} values)", a.width,
            a.height, a.channels, a.pixels.size(), b.width, b.height, b.channels, b.pixels.size()));
    }
    const OIIO::ImageSpec spec(a.width, a.height, a.channels, OIIO::TypeDesc::FLOAT);
    // ImageBuf wraps the buffers without copying; compare only reads them.
    const OIIO::ImageBuf buffer_a(spec, const_cast<float*>(a.pixels.data()));
    const OIIO::ImageBuf buffer_b(spec, const_cast<float*>(b.pixels.data()));
    const OIIO::ImageBufAlgo::CompareResults results =
        OIIO::ImageBufAlgo::compare(buffer_a, buffer_b, fail_threshold, warn_threshold);
    // `error` is also set when some pixel fails; only without failures does it mean that the
    // comparison itself could not run.
    if (results.error && results.nfail == 0) {
        std::string message = buffer_a.geterror();
        if (message.empty()) message = buffer_b.geterror();
        if (message.empty()) message = OIIO::geterror();
        if (message.empty()) message = "no reason given";
        throw std::runtime_error(fmt::format("OpenImageIO compare failed: {}", message));
    }
    PixelComparison out;
    out.mean_error = results.meanerror;
    out.rms_error = results.rms_error;
    out.psnr = results.PSNR;
    out.max_error = results.maxerror;
    out.max_x = results.maxx;
    out.max_y = results.maxy;
    out.max_channel = results.maxc;
    out.warn_count = std::int64_t(results.nwarn);
    out.fail_count = std::int64_t(results.nfail);
    return out;
}

std::string openimageio_version() {
    const int v = OIIO::openimageio_version();
    return fmt::format("{}.{}.{}", v / 10000, v / 100 % 100, v % 100);
}

}  // namespace lbmtrace
