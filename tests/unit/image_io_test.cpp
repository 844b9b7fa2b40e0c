// Images round-trip through EXR (exact in float) and PNG (sRGB, clamped, rounded to nearest),
// and failures are InputError naming the file.
#include "common/image_io.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"

namespace fs = std::filesystem;
using lbmtrace::Image;

namespace {

class ImageIoTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        directory_ = fs::temp_directory_path() / (std::string("lbmtrace_image_") + info->name() +
                                                  "_" + std::to_string(::getpid()));
        fs::remove_all(directory_);
        fs::create_directories(directory_);
    }
    void TearDown() override { fs::remove_all(directory_); }

    /// A gradient with out-of-range values; row 0 is distinct from the others.
    static Image make_image(int channels) {
        Image image;
        image.width = 13;
        image.height = 6;
        image.channels = channels;
        image.pixels.resize(std::size_t(image.width) * image.height * channels);
        for (int y = 0; y < image.height; ++y)
            for (int x = 0; x < image.width; ++x)
                for (int c = 0; c < channels; ++c)
                    image.pixels[image.index(x, y, c)] =
                        y == 0 ? (c == 0 ? 1.0f : 0.0f)
                               : -0.2f + 1.5f * float(x) / float(image.width - 1) +
                                     0.01f * float(y + c);
        return image;
    }

    static std::string input_error_message(const std::function<void()>& f) {
        try {
            f();
        } catch (const lbmtrace::InputError& e) {
            std::printf("message: %s\n", e.what());
            return e.what();
        }
        ADD_FAILURE() << "expected InputError";
        return "";
    }

    /// Reading the image fuzz corpus's `name` is refused with an error that names the file and
    /// holds `reason`.
    static void expect_corpus_image_refused(const std::string& name, const std::string& reason) {
        const fs::path file =
            fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "image" / name;
        const std::string message = input_error_message([&] { lbmtrace::read_image(file); });
        EXPECT_NE(message.find(file.string()), std::string::npos) << message;
        EXPECT_NE(message.find(reason), std::string::npos) << message;
    }

    fs::path directory_;
};

TEST_F(ImageIoTest, SrgbTransferFunction) {
    EXPECT_FLOAT_EQ(lbmtrace::linear_to_srgb(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(lbmtrace::linear_to_srgb(1.0f), 1.0f);
    EXPECT_NEAR(lbmtrace::linear_to_srgb(0.5f), 0.735357f, 1e-6f);
    EXPECT_NEAR(lbmtrace::linear_to_srgb(0.001f), 0.01292f, 1e-7f);  // linear toe
    float worst = 0.0f;
    for (int i = 0; i <= 1000; ++i) {
        const float v = float(i) / 1000.0f;
        worst =
            std::max(worst, std::abs(lbmtrace::srgb_to_linear(lbmtrace::linear_to_srgb(v)) - v));
    }
    std::printf("sRGB encode/decode round trip: max error %.3g (bound 1e-6)\n", worst);
    EXPECT_LE(worst, 1e-6f);
}

TEST_F(ImageIoTest, ExrFloatRoundTripIsExact) {
    const Image image = make_image(3);
    const fs::path path = directory_ / "frame.exr";
    lbmtrace::write_image(path, image);
    const Image back = lbmtrace::read_image(path);
    EXPECT_EQ(back.width, image.width);
    EXPECT_EQ(back.height, image.height);
    EXPECT_EQ(back.channels, image.channels);
    EXPECT_EQ(back.pixels, image.pixels);
    EXPECT_EQ(std::distance(fs::directory_iterator(directory_), fs::directory_iterator()), 1);
}

TEST_F(ImageIoTest, ExrHalfRoundTripWithinHalfPrecision) {
    const Image image = make_image(4);
    const fs::path path = directory_ / "frame_half.exr";
    lbmtrace::write_image(path, image, {.exr_half = true, .exr_compression = "piz"});
    const Image back = lbmtrace::read_image(path);
    ASSERT_EQ(back.pixels.size(), image.pixels.size());
    float worst = 0.0f;
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const float v = image.pixels[i];
        worst = std::max(worst, std::abs(back.pixels[i] - v) / std::max(std::abs(v), 1e-3f));
    }
    std::printf("EXR half: max relative error %.3g (bound 1e-3)\n", worst);
    EXPECT_LE(worst, 1e-3f);
}

TEST_F(ImageIoTest, PngIsSrgbClampedAndRoundedToNearest) {
    const Image image = make_image(3);
    const fs::path path = directory_ / "frame.png";
    lbmtrace::write_image(path, image);
    const Image back = lbmtrace::read_image(path);
    ASSERT_EQ(back.width, image.width);
    ASSERT_EQ(back.height, image.height);
    ASSERT_EQ(back.channels, 3);
    float worst = 0.0f;
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const float clamped = std::clamp(image.pixels[i], 0.0f, 1.0f);
        const float code = std::round(lbmtrace::linear_to_srgb(clamped) * 255.0f);
        const float expected = lbmtrace::srgb_to_linear(code / 255.0f);
        worst = std::max(worst, std::abs(back.pixels[i] - expected));
    }
    std::printf("PNG: max deviation from the rounded sRGB code %.3g (bound 1e-6)\n", worst);
    EXPECT_LE(worst, 1e-6f);
    // Top row first: pixel (5, 0) is pure red.
    EXPECT_FLOAT_EQ(back.pixels[back.index(5, 0, 0)], 1.0f);
    EXPECT_FLOAT_EQ(back.pixels[back.index(5, 0, 1)], 0.0f);
}

TEST_F(ImageIoTest, PngRoundsHalfwayCodesUp) {
    // Linear values whose sRGB code is just above and just below k + 0.5 for k = 127.
    Image image{
        2,
        1,
        1,
        {lbmtrace::srgb_to_linear(127.6f / 255.0f), lbmtrace::srgb_to_linear(127.4f / 255.0f)}};
    const fs::path path = directory_ / "rounding.png";
    lbmtrace::write_image(path, image);
    const Image back = lbmtrace::read_image(path);
    EXPECT_NEAR(lbmtrace::linear_to_srgb(back.pixels[0]) * 255.0f, 128.0f, 1e-3f);
    EXPECT_NEAR(lbmtrace::linear_to_srgb(back.pixels[1]) * 255.0f, 127.0f, 1e-3f);
}

TEST_F(ImageIoTest, PngAlphaStaysLinearAndStraight) {
    Image image{1, 1, 4, {0.5f, 0.25f, 0.0f, 0.5f}};
    const fs::path path = directory_ / "alpha.png";
    lbmtrace::write_image(path, image);
    const Image back = lbmtrace::read_image(path);
    ASSERT_EQ(back.channels, 4);
    EXPECT_NEAR(back.pixels[3], 128.0f / 255.0f, 1e-6f);      // alpha: linear code
    EXPECT_NEAR(back.pixels[0], 0.5f, 0.5f / 255.0f * 2.0f);  // colour not premultiplied
    EXPECT_NEAR(back.pixels[1], 0.25f, 0.25f / 255.0f * 4.0f);
}

TEST_F(ImageIoTest, UnsupportedExtensionNamesTheFile) {
    const fs::path path = directory_ / "frame.tif";
    const std::string message =
        input_error_message([&] { lbmtrace::write_image(path, make_image(3)); });
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(path));
}

TEST_F(ImageIoTest, MissingAndCorruptFilesNameTheFile) {
    const fs::path missing = directory_ / "missing.exr";
    std::string message = input_error_message([&] { lbmtrace::read_image(missing); });
    EXPECT_NE(message.find(missing.string()), std::string::npos) << message;

    const fs::path corrupt = directory_ / "corrupt.png";
    std::ofstream(corrupt) << "not a PNG at all";
    message = input_error_message([&] { lbmtrace::read_image(corrupt); });
    EXPECT_NE(message.find(corrupt.string()), std::string::npos) << message;
}

// Found with the image fuzz target: a PNG header claiming 60000 x 60000 pixels made read_image
// allocate 43 GB for them before reading any (std::bad_alloc, `lbmtrace diff` exit 1).
TEST_F(ImageIoTest, HeaderClaimingMoreThanTheLargestFrameIsRefusedBeforeAllocating) {
    const fs::path huge = fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "image" /
                          "near_huge_ihdr.png";
    const std::string message = input_error_message([&] { lbmtrace::read_image(huge); });
    EXPECT_NE(message.find(huge.string()), std::string::npos) << message;
    EXPECT_NE(message.find("60000 x 60000 pixels with 3 channels"), std::string::npos) << message;
}

// Found with the image fuzz target (clean-clone CI): this 671-byte EXR (a mutated
// rgba_half_piz.exr) has a data window of 4128773 x 1 pixels, within the pixel count allowed,
// and OpenEXR's PIZ reader sized its buffers by the width times 32 lines: 8.4 GB under ASan.
TEST_F(ImageIoTest, ExrWiderThanTheLargestFrameIsRefusedBeforeOpenExrAllocates) {
    expect_corpus_image_refused("image_oom_wide_piz.exr",
                                "is 4128773 x 1 pixels; expected at most 16384 a side");
}

// Found with the image fuzz target (clean-clone CI of e55982b): this 1830-byte EXR (a mutated
// rgb_mipmap_tiled.exr) keeps its 64 x 48 data window but claims tiles of 64 x 1441856 pixels.
// OpenEXR allocated a tile buffer of 1.1 GB and freeing it under ASan ran past the 10 s limit.
TEST_F(ImageIoTest, ExrTilesLargerThanTheLargestFrameAreRefusedBeforeOpenExrAllocates) {
    expect_corpus_image_refused("image_timeout_tall_tiles.exr",
                                "tiles are 64 x 1441856 pixels; expected at most 16384 a side");
}

// Found with the image fuzz target (clean-clone CI): the tEXt chunk of this 361-byte PNG
// claims 1869636974 bytes. libpng allocated them (1.87 GB, ASan's out-of-memory report) while
// OpenImageIO opened the file. The chunk walk refuses it first, naming the chunk and the lengths.
TEST_F(ImageIoTest, PngChunkLongerThanTheFileIsRefusedBeforeLibpngAllocatesIt) {
    const fs::path corrupt = fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "image" /
                             "image_oom_text_chunk.png";
    const std::string message = input_error_message([&] { lbmtrace::read_image(corrupt); });
    EXPECT_NE(message.find(corrupt.string()), std::string::npos) << message;
    EXPECT_NE(message.find("chunk tEXt claims 1869636974 bytes, 295 are left"), std::string::npos)
        << message;

    // Every other way a chunk walk can fail, each on a valid PNG cut or patched.
    const fs::path valid =
        fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "image" / "rgb_u8.png";
    std::ifstream in(valid, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 40u);
    auto refusal = [&](const std::string& patched) {
        const fs::path path = directory_ / "patched.png";
        std::ofstream(path, std::ios::binary) << patched;
        return input_error_message([&] { lbmtrace::read_image(path); });
    };
    // Cut 5 bytes into the chunk after IHDR (8 + 25 = 33): too few bytes for a chunk's frame.
    EXPECT_NE(refusal(bytes.substr(0, 38)).find("a chunk is cut short (5 bytes left"),
              std::string::npos);
    std::string not_letters = bytes;
    not_letters[33 + 4] = '\x01';
    EXPECT_NE(refusal(not_letters).find("a chunk's type is not four letters at byte 37"),
              std::string::npos);
    std::string compressed = bytes;  // the chunk after IHDR renamed zTXt with a length of 1 MiB
    compressed.replace(33, 8, std::string("\x00\x10\x00\x00zTXt", 8));
    compressed += std::string(1 << 20, '\0');
    EXPECT_NE(refusal(compressed)
                  .find("compressed chunk zTXt holds 1048576 bytes; expected at "
                        "most 262144"),
              std::string::npos);
    // The valid file is read as before.
    EXPECT_EQ(lbmtrace::read_image(valid).width, 6);
}

// Found with the image fuzz target: attribute 'ring' of this 626-byte EXR claims 1768882176
// bytes. OpenEXR trusted it: 1.1 s in OpenImageIO's reader (6 to 9 s under ASan, over
// libFuzzer's 10 s limit) before it failed. The header walk refuses it before OpenImageIO opens
// the file, in less than a valid EXR of the same size (626 bytes) takes to read.
TEST_F(ImageIoTest, ExrAttributeLargerThanTheFileIsRefusedBeforeOpenImageIOReadsIt) {
    const fs::path corpus = fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "image";
    const fs::path valid = corpus / "y_float_none.exr",
                   corrupt = corpus / "image_timeout_3f8f0933.exr";
    ASSERT_EQ(fs::file_size(valid), fs::file_size(corrupt));
    auto best_of_three = [](const std::function<void()>& f) {
        double best = 1e30;
        for (int n = 0; n < 3; ++n) {
            const auto start = std::chrono::steady_clock::now();
            f();
            best = std::min(
                best,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        }
        return best;
    };
    const double valid_seconds = best_of_three([&] { lbmtrace::read_image(valid); });
    std::string message;
    const double corrupt_seconds = best_of_three(
        [&] { message = input_error_message([&] { lbmtrace::read_image(corrupt); }); });
    EXPECT_NE(message.find(corrupt.string()), std::string::npos) << message;
    EXPECT_NE(message.find("attribute 'ring'"), std::string::npos) << message;
    EXPECT_NE(message.find("claims 1768882176 bytes, 352 are left"), std::string::npos) << message;
    // Refusing reads a few header bytes; reading the valid file parses the same header and its
    // pixels. The bound is the valid read's time: a margin of 1x, still a thousand times below
    // the 1.1 s OpenImageIO spent on the file.
    std::printf("refused in %.6f s; bound: a valid %ju-byte EXR's read, %.6f s\n", corrupt_seconds,
                std::uintmax_t(fs::file_size(valid)), valid_seconds);
    EXPECT_LT(corrupt_seconds, valid_seconds);
}

// Found with the image fuzz target (clean-clone CI of b6da950): this 573-byte two-part EXR (a
// mutated y_two_parts.exr) gives its displayWindow, a box2i, a size of 39 bytes. OpenEXR 3.1
// reads the 16 bytes of a box2i whatever the size says, so it read the next attribute from the
// middle of the value, and a string there claimed 509 MB: ASan's out-of-memory report. The
// header walk checked the size against the bytes left only; it now holds every type whose
// value OpenEXR reads without its size to that type's size, and walks the three it reads by
// their content (chlist, stringvector, preview).
TEST_F(ImageIoTest, ExrAttributeSizesOpenExrDoesNotReadByAreChecked) {
    expect_corpus_image_refused("image_oom_box_size.exr",
                                "attribute 'displayWindow' (type 'box2i') claims 39 bytes, where "
                                "a box2i has 16");
    // A valid file with one attribute put first, as a writer may (the order is free).
    const fs::path valid =
        fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "image" / "y_float_none.exr";
    std::ifstream in(valid, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 8u);
    const auto le32 = [](std::uint32_t v) {
        std::string out(4, '\0');
        for (int k = 0; k < 4; ++k) out[std::size_t(k)] = char((v >> (8 * k)) & 0xffu);
        return out;
    };
    // Its two chunks (3 x 2 floats, no compression: a line each) are indexed by the 8-byte file
    // offsets that follow the header; the first points just past the table.
    const auto le64_at = [&](std::size_t at) {
        std::uint64_t v = 0;
        for (int k = 7; k >= 0; --k) v = (v << 8) | std::uint8_t(bytes[at + std::size_t(k)]);
        return v;
    };
    std::size_t table = 0;
    for (std::size_t at = 8; at + 16 <= bytes.size() && table == 0; ++at)
        if (le64_at(at) == at + 16 && le64_at(at + 8) > at + 16) table = at;
    ASSERT_GT(table, 0u);
    const auto with_attribute = [&](const std::string& name, const std::string& type,
                                    const std::string& value, int claimed) {
        std::string inserted = name + '\0' + type + '\0' + le32(std::uint32_t(claimed)) + value;
        std::string file_bytes = bytes.substr(0, 8) + inserted + bytes.substr(8);
        for (std::size_t k = 0; k < 2; ++k) {  // the chunks moved by what was inserted
            std::uint64_t offset = le64_at(table + 8 * k) + inserted.size();
            for (std::size_t b = 0; b < 8; ++b, offset >>= 8)
                file_bytes[inserted.size() + table + 8 * k + b] = char(offset & 0xffu);
        }
        const fs::path file = directory_ / (name + ".exr");
        std::ofstream(file, std::ios::binary) << file_bytes;
        return file;
    };
    const auto refused = [&](const fs::path& file, const std::string& reason) {
        const std::string message = input_error_message([&] { lbmtrace::read_image(file); });
        EXPECT_NE(message.find(file.string()), std::string::npos) << message;
        EXPECT_NE(message.find(reason), std::string::npos) << message;
    };
    // Each well-formed attribute reads back; each one whose content disagrees with its size is
    // refused, naming it.
    const std::string channel =
        std::string("Z") + '\0' + le32(2) + std::string(4, '\0') + le32(1) + le32(1);
    const std::string chlist = channel + '\0';
    EXPECT_NO_THROW(lbmtrace::read_image(
        with_attribute("extraChannels", "chlist", chlist, int(chlist.size()))));
    refused(with_attribute("shortChannels", "chlist", chlist + "xyz", int(chlist.size()) + 3),
            "channel list 'shortChannels' ends at byte");
    const std::string strings = le32(2) + "ab" + le32(0);
    EXPECT_NO_THROW(lbmtrace::read_image(
        with_attribute("notes", "stringvector", strings, int(strings.size()))));
    const std::string long_string = le32(1u << 30) + "abcd";
    refused(with_attribute("notes", "stringvector", long_string, int(long_string.size())),
            "string vector 'notes' holds a string of 1073741824 bytes past its 8 bytes");
    const std::string preview = le32(1) + le32(1) + std::string(4, '\x7f');
    EXPECT_NO_THROW(
        lbmtrace::read_image(with_attribute("thumb", "preview", preview, int(preview.size()))));
    const std::string big_preview = le32(60000) + le32(60000) + std::string(4, '\x7f');
    refused(with_attribute("thumb", "preview", big_preview, int(big_preview.size())),
            "preview 'thumb' of 60000 x 60000 pixels does not fill its 12 bytes");
    refused(with_attribute("pixelAspectRatio", "float", "abcdefgh", 8),
            "attribute 'pixelAspectRatio' (type 'float') claims 8 bytes, where a float has 4");
}

// Found with the image fuzz target (tools/fuzz image 120, after the fix above): this 1807-byte
// two-part EXR's channel 'Y' has a pixel type outside uint, half and float. OpenEXR 3.1 reads it
// into its enum unchecked, and OpenImageIO 2.4 then fails an assertion and aborts the process
// ("Unknown Imf::PixelType"): exit 134 from `lbmtrace diff`.
TEST_F(ImageIoTest, ExrChannelOfAnUnknownPixelTypeIsRefusedBeforeOpenImageIOAborts) {
    expect_corpus_image_refused("image_abort_pixel_type.exr",
                                "channel 'Y' has pixel type -201326592; expected 0 (uint), 1 "
                                "(half) or 2 (float)");
}

TEST_F(ImageIoTest, MalformedImageIsRejected) {
    Image image = make_image(3);
    image.pixels.pop_back();
    EXPECT_THROW(lbmtrace::write_image(directory_ / "bad.exr", image), std::invalid_argument);
}

TEST_F(ImageIoTest, VersionIsReported) {
    const std::string version = lbmtrace::openimageio_version();
    std::printf("OpenImageIO %s\n", version.c_str());
    EXPECT_EQ(version.rfind("2.", 0), 0u);
}

}  // namespace
