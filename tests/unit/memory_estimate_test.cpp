// The memory estimate against what the reference lattice really allocates, the --max-memory
// syntax, and the refusal message.
#include "common/memory_estimate.h"

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace {
namespace {

template <class T>
std::int64_t bytes_of(const std::vector<T>& v) {
    return std::int64_t(v.size() * sizeof(T));
}

/// What the lattice state of a free-surface scene with a bubble holds, field by field, after a
/// step (the next flags' rows are opened by the first conversion).
template <class T>
std::int64_t lattice_state_bytes(const Scene& scene) {
    lbm::Simulation<T> sim(scene);
    sim.step();
    EXPECT_TRUE(sim.free_surface());
    const lbm::LatticeState<T>& s = sim.state();
    return bytes_of(s.distributions[0]) + bytes_of(s.distributions[1]) + bytes_of(s.flags) +
           bytes_of(s.wall_face) + bytes_of(s.mass) + std::int64_t(s.rho.bytes()) +
           bytes_of(s.fill) + std::int64_t(s.excess.bytes()) + std::int64_t(s.next_flags.bytes()) +
           bytes_of(s.active_rows) + bytes_of(s.bubble);
}

Scene bubble_scene() {
    return parse_scene(nlohmann::json::parse(R"({"name": "bubble", "domain": {"cells": [20, 12, 9]},
        "liquid": [{"box": {"min": [0, 0, 0], "max": [20, 8, 9]}}],
        "gas": [{"sphere": {"center": [10, 4, 4.5], "radius": 2.5}}],
        "physics": {"gas_pressure": "bubbles"}})"),
                       "bubble.json");
}

// The estimate is an upper bound of the lattice state, and a close one: over the state it
// counts only, on purpose, the labels a relabelling of gas regions holds for a moment (4 B a
// storage cell) and the next flags of the rows that are not open (at most 1 B a storage cell:
// every row may be active).
TEST(MemoryEstimate, LatticeMatchesTheReferenceState) {
    const Scene scene = bubble_scene();
    const std::int64_t storage =
        std::int64_t(scene.cells.x + 2) * (scene.cells.y + 2) * (scene.cells.z + 2);
    const std::int64_t allowance = storage * (4 + 1);
    for (const int scalar_bytes : {4, 8}) {
        MemoryEstimate estimate;
        add_lattice(estimate, scene, scalar_bytes);
        const std::int64_t actual = scalar_bytes == 4 ? lattice_state_bytes<float>(scene)
                                                      : lattice_state_bytes<double>(scene);
        std::printf(
            "  %s: estimate %lld bytes (%s), state %lld bytes, ratio %.3f; over the state by "
            "%lld bytes (bound %lld: labels and closed rows' next flags)\n",
            scalar_bytes == 4 ? "float" : "double", (long long)estimate.lattice,
            estimate.lattice_text.c_str(), (long long)actual,
            double(estimate.lattice) / double(actual), (long long)(estimate.lattice - actual),
            (long long)allowance);
        EXPECT_GE(estimate.lattice, actual);
        EXPECT_LE(estimate.lattice - actual, allowance);
    }
}

TEST(MemoryEstimate, A1200CubeIsHundredsOfGigabytes) {
    Scene scene = bubble_scene();
    scene.cells = {1200, 1200, 1200};
    MemoryEstimate estimate;
    add_lattice(estimate, scene, 8);
    add_snapshot(estimate, scene);
    std::printf("  %s = %s\n", estimate.describe().c_str(), memory_text(estimate.total()).c_str());
    EXPECT_EQ(lattice_bytes_per_cell(8, false), 178);
    EXPECT_EQ(lattice_bytes_per_cell(8, true), 179);
    EXPECT_EQ(lattice_bytes_per_cell(4, false), 94);
    EXPECT_EQ(estimate.lattice,
              std::int64_t(1202) * 1202 * 1202 * 178 + std::int64_t(1200) * 1200 * 96);
    EXPECT_EQ(memory_text(estimate.lattice), "288.0 GiB");
    EXPECT_NE(estimate.describe().find(
                  "1202 x 1202 x 1202 storage cells x 178 bytes + 1440000 rows x 96 bytes, double"),
              std::string::npos)
        << estimate.describe();
}

TEST(MemoryEstimate, MaxMemorySyntax) {
    EXPECT_EQ(parse_memory_size("1048576"), 1 << 20);
    EXPECT_EQ(parse_memory_size("512M"), std::int64_t(512) << 20);
    EXPECT_EQ(parse_memory_size("8G"), std::int64_t(8) << 30);
    EXPECT_EQ(parse_memory_size("8g"), std::int64_t(8) << 30);
    EXPECT_EQ(parse_memory_size("1.5GiB"), std::int64_t(3) << 29);
    EXPECT_EQ(parse_memory_size("2TB"), std::int64_t(2) << 40);
    for (const char* bad : {"", "lots", "8X", "0", "-5G", "1K", "1e30G", "nan"}) {
        try {
            parse_memory_size(bad);
            ADD_FAILURE() << "'" << bad << "' was accepted";
        } catch (const InputError& e) {
            std::printf("  %s\n", e.what());
            EXPECT_EQ(std::string(e.what()).rfind(std::string("--max-memory ") + bad + ": ", 0), 0u)
                << e.what();
        }
    }
}

TEST(MemoryEstimate, RefusalNamesFileCellsAndBothFigures) {
    Scene scene = bubble_scene();
    scene.file = "bubble.json";
    MemoryEstimate estimate;
    add_lattice(estimate, scene, 8);
    add_snapshot(estimate, scene);
    EXPECT_NO_THROW(check_memory(scene, estimate, std::int64_t(1) << 30));
    try {
        check_memory(scene, estimate, std::int64_t(1) << 19);
        ADD_FAILURE() << "512 KiB was enough";
    } catch (const InputError& e) {
        const std::string message = e.what();
        std::printf("  %s\n", message.c_str());
        EXPECT_EQ(message.rfind("bubble.json: /domain/cells: [20,12,9] needs about 725.6 KiB", 0),
                  0u)
            << message;
        EXPECT_NE(message.find("more than the 512.0 KiB --max-memory"), std::string::npos)
            << message;
    }
}

}  // namespace
}  // namespace lbmtrace
