// Checkpoint files (common/checkpoint_file.h): sections come back as written; every flipped
// byte and every truncation is refused; a foreign identity is named field by field; and the
// reference simulation restored from its saved state goes on bitwise as the original.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

#include "common/checkpoint_file.h"
#include "common/errors.h"
#include "common/scene.h"
#include "reference/lbm/simulation.h"

namespace {

namespace fs = std::filesystem;
using namespace lbmtrace;

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

Checkpoint small_checkpoint() {
    Checkpoint c;
    c.identity.command = "simulate";
    c.identity.scene_name = "drop";
    c.identity.scene_hash = fnv1a_hex("scene");
    c.identity.precision = "float";
    c.identity.backend = "reference";
    c.identity.cells = "4x4x4";
    c.identity.run_settings = "steps 10 every 5";
    c.identity.step = 7;
    c.sections.put_vector("values", std::vector<float>{1.5f, -2.0f, 3.25f});
    c.sections.put_value<std::int64_t>("step", 7);
    c.sections.put_bytes("text", "step,mass\n0,1\n");
    return c;
}

TEST(CheckpointFile, SectionsAndIdentityComeBackAsWritten) {
    test::TempDir tmp("checkpoint_file");
    const fs::path path = checkpoint_path(tmp.path(), 7);
    write_checkpoint(path, small_checkpoint());
    const Checkpoint back = read_checkpoint(path);
    EXPECT_EQ(back.identity.step, 7);
    EXPECT_EQ(back.identity.scene_hash, fnv1a_hex("scene"));
    EXPECT_NO_THROW(check_identity(path, back.identity, small_checkpoint().identity));
    EXPECT_EQ(back.sections.get_vector<float>("values", 3),
              (std::vector<float>{1.5f, -2.0f, 3.25f}));
    EXPECT_EQ(back.sections.get_value<std::int64_t>("step"), 7);
    EXPECT_EQ(back.sections.bytes("text"), "step,mass\n0,1\n");
    EXPECT_THROW(back.sections.get_vector<float>("values", 4), InputError);
    EXPECT_THROW(back.sections.bytes("missing"), InputError);
}

TEST(CheckpointFile, EveryFlippedByteAndEveryTruncationIsRefused) {
    test::TempDir tmp("checkpoint_file");
    const fs::path path = tmp.path() / "step_000000007.ckpt";
    write_checkpoint(path, small_checkpoint());
    const std::string good = read_bytes(path);
    int flips_refused = 0, cuts_refused = 0;
    const fs::path bad = tmp.path() / "bad.ckpt";
    for (std::size_t i = 0; i < good.size(); ++i) {
        std::string bytes = good;
        bytes[i] ^= char(1 << (i % 8));
        write_bytes(bad, bytes);
        try {
            read_checkpoint(bad);
        } catch (const InputError&) {
            ++flips_refused;
        }
    }
    for (std::size_t size = 0; size < good.size(); ++size) {
        write_bytes(bad, good.substr(0, size));
        try {
            read_checkpoint(bad);
        } catch (const InputError& e) {
            ++cuts_refused;
            if (size == good.size() - 1) {
                EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos);
            }
        }
    }
    std::printf(
        "%zu-byte checkpoint: %d of %zu one-bit flips refused, %d of %zu truncations "
        "refused\n",
        good.size(), flips_refused, good.size(), cuts_refused, good.size());
    EXPECT_EQ(flips_refused, int(good.size()));
    EXPECT_EQ(cuts_refused, int(good.size()));
}

TEST(CheckpointFile, ForeignIdentityNamesTheFieldAndBothValues) {
    const CheckpointIdentity mine = small_checkpoint().identity;
    CheckpointIdentity other = mine;
    other.precision = "double";
    try {
        check_identity("x.ckpt", other, mine);
        ADD_FAILURE() << "accepted another precision";
    } catch (const InputError& e) {
        std::printf("%s\n", e.what());
        EXPECT_NE(std::string(e.what()).find("x.ckpt: precision is 'double', this run's is "
                                             "'float'"),
                  std::string::npos);
    }
    other = mine;
    other.cells = "8x8x8";
    EXPECT_THROW(check_identity("x.ckpt", other, mine), InputError);
    other = mine;
    other.step = 99;  // the step is what differs between checkpoints of one run
    EXPECT_NO_THROW(check_identity("x.ckpt", other, mine));
}

TEST(CheckpointFile, PruneKeepsTheNewest) {
    test::TempDir tmp("checkpoint_file");
    for (int step : {5, 10, 100, 20})
        write_checkpoint(checkpoint_path(tmp.path(), step), small_checkpoint());
    prune_checkpoints(tmp.path(), 2);
    const auto left = list_checkpoints(tmp.path());
    ASSERT_EQ(left.size(), 2u);
    EXPECT_EQ(left[0].filename(), "step_000000100.ckpt");
    EXPECT_EQ(left[1].filename(), "step_000000020.ckpt");
}

/// Every section of the simulation's saved state, for a bitwise comparison.
template <class T>
std::map<std::string, std::string> saved(const lbm::Simulation<T>& sim) {
    CheckpointSections sections;
    sim.save_state(sections);
    return sections.all();
}

template <class T>
void restored_run_goes_on_bitwise() {
    // gas_bubble at 16 cells: free surface, gravity, an enclosed bubble with its own pressure.
    const Scene scene =
        rescale(load_scene(fs::path(LBMTRACE_SOURCE_DIR) / "golden/gas_bubble/scene.json"), 16);
    lbm::Simulation<T> original(scene);
    original.advance(40);
    CheckpointSections state;
    original.save_state(state);
    lbm::Simulation<T> restored(scene), fresh(scene);
    restored.advance(7);  // every field that the restore missed would show
    restored.restore_state(state);
    EXPECT_EQ(restored.steps_done(), 40);
    original.advance(60);
    restored.advance(60);
    fresh.advance(100);  // the same 100 steps without a checkpoint
    const auto a = saved(original), b = saved(restored), c = saved(fresh);
    int equal = 0;
    for (const auto& [name, bytes] : a) {
        EXPECT_TRUE(bytes == b.at(name)) << name << " differs after the restore";
        equal += bytes == b.at(name);
    }
    std::printf(
        "%s: after 40 + 60 steps, %d of %zu state sections bitwise equal to the restored "
        "run's; uninterrupted 100 steps equal too: %s; stats mass %.17g vs %.17g\n",
        sizeof(T) == 4 ? "float" : "double", equal, a.size(), a == c ? "yes" : "NO",
        original.stats().mass, restored.stats().mass);
    EXPECT_TRUE(a == c);
    EXPECT_EQ(original.stats().mass, restored.stats().mass);
    EXPECT_EQ(original.stats().mass_drift, restored.stats().mass_drift);
}

TEST(SimulationState, RestoredFloatRunGoesOnBitwise) {
    restored_run_goes_on_bitwise<float>();
}
TEST(SimulationState, RestoredDoubleRunGoesOnBitwise) {
    restored_run_goes_on_bitwise<double>();
}

TEST(SimulationState, SectionOfTheWrongSizeIsRefused) {
    const Scene scene =
        rescale(load_scene(fs::path(LBMTRACE_SOURCE_DIR) / "golden/gas_bubble/scene.json"), 16);
    lbm::Simulation<float> sim(scene);
    CheckpointSections state;
    sim.save_state(state);
    state.put_vector("lattice.fill", std::vector<float>(10, 0.5f));
    state.source = "test.ckpt";
    lbm::Simulation<float> other(scene);
    try {
        other.restore_state(state);
        ADD_FAILURE() << "accepted a fill of 10 values";
    } catch (const InputError& e) {
        std::printf("%s\n", e.what());
        EXPECT_NE(std::string(e.what()).find("lattice.fill"), std::string::npos);
    }
}

}  // namespace
