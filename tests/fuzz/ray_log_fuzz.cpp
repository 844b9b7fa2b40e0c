// libFuzzer target: the lines of a `lbmtrace ray --json` log.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Lines the parser refuses (std::invalid_argument) are skipped inside.
    lbmtrace::fuzz::read_ray_log_input(std::string_view(reinterpret_cast<const char*>(data), size));
    return 0;
}
