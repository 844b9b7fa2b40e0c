// libFuzzer target: an image as `lbmtrace diff` reads it (EXR or PNG, by its first bytes).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "common/errors.h"
#include "tests/fuzz/fuzz_inputs.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bool png = size >= 4 && std::memcmp(data, "\x89PNG", 4) == 0;
    try {
        lbmtrace::fuzz::read_image_input(
            lbmtrace::fuzz::input_file(data, size, png ? ".png" : ".exr"));
    } catch (const lbmtrace::InputError&) {
        // The expected answer to a bad image.
    }
    return 0;
}
