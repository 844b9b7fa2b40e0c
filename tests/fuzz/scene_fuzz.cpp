// libFuzzer target: a scene file, render section and derived values included.
#include <cstddef>
#include <cstdint>

#include "common/errors.h"
#include "tests/fuzz/fuzz_inputs.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        lbmtrace::fuzz::read_scene_input(lbmtrace::fuzz::input_file(data, size, ".json"));
    } catch (const lbmtrace::InputError&) {
        // The expected answer to a bad scene.
    }
    return 0;
}
