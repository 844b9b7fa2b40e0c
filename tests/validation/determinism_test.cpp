// Bitwise determinism: drop_splash at 32^3 for 300 free-surface steps with 1, 2 and 4 threads
// gives the same snapshot (fill, density, velocity, flags), the same stats mass and the same
// lattice state (distributions and free-surface fields), bit for bit. Each run happens inside a
// task_arena of that many threads (with a global_control allowing 4), so 4 threads are 4 worker
// slots even on a 2-core machine.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

#include "common/scene.h"
#include "reference/lbm/simulation.h"
#include "tests/support/bitwise.h"

namespace lbmtrace {
namespace {

constexpr int cells = 32;
constexpr int steps = 300;
constexpr int thread_counts[] = {1, 2, 4};

using test::differing;

/// Counts the distinct threads that joined an arena.
class ThreadCounter : public tbb::task_scheduler_observer {
  public:
    explicit ThreadCounter(tbb::task_arena& arena) : tbb::task_scheduler_observer(arena) {
        observe(true);
    }
    ~ThreadCounter() override { observe(false); }
    void on_scheduler_entry(bool) override {
        std::lock_guard<std::mutex> lock(mutex_);
        ids_.insert(std::this_thread::get_id());
    }
    std::size_t count() {
        std::lock_guard<std::mutex> lock(mutex_);
        return ids_.size();
    }

  private:
    std::mutex mutex_;
    std::set<std::thread::id> ids_;
};

template <class T>
struct Run {
    Snapshot snapshot;
    lbm::SimulationStats stats;
    std::vector<T> distributions, mass, fill, excess;
    std::vector<std::uint8_t> flags;
    int concurrency = 0;      ///< the arena's max_concurrency
    std::size_t threads = 0;  ///< distinct threads that took part
    double seconds = 0;
};

template <class T>
Run<T> run(const Scene& scene, int threads) {
    Run<T> r;
    tbb::task_arena arena(threads);
    ThreadCounter counter(arena);
    arena.execute([&] {
        r.concurrency = tbb::this_task_arena::max_concurrency();
        const auto start = std::chrono::steady_clock::now();
        lbm::Simulation<T> sim(scene);
        sim.advance(steps);
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        r.snapshot = sim.snapshot();
        r.stats = sim.stats();
        const auto& s = sim.state();
        r.distributions = s.distributions[s.current];
        r.mass = s.mass;
        r.fill = s.fill;
        r.excess = s.excess.dense();
        r.flags = s.flags;
    });
    r.threads = counter.count();
    return r;
}

template <class T>
void check_determinism(ExcessMassModel excess = ExcessMassModel::even) {
    Scene scene = rescale(load_scene(LBMTRACE_SOURCE_DIR "/golden/drop_splash/scene.json"), cells);
    scene.physics.excess_mass = excess;
    tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 4);
    std::vector<Run<T>> runs;
    const char* precision = sizeof(T) == 4 ? "float" : "double";
    for (int threads : thread_counts) {
        runs.push_back(run<T>(scene, threads));
        std::printf("determinism %-6s arena of %d: max_concurrency %d, %zu threads took part\n",
                    precision, threads, runs.back().concurrency, runs.back().threads);
        EXPECT_EQ(runs.back().concurrency, threads);
    }
    const Run<T>& ref = runs[0];
    ASSERT_GT(ref.stats.interface, 0) << "the run must exercise the free surface";
    for (std::size_t k = 1; k < runs.size(); ++k) {
        const Run<T>& o = runs[k];
        const std::int64_t d_fill = differing(ref.snapshot.fill, o.snapshot.fill);
        const std::int64_t d_density = differing(ref.snapshot.density, o.snapshot.density);
        const std::int64_t d_velocity = differing(ref.snapshot.velocity, o.snapshot.velocity);
        const std::int64_t d_flags = differing(ref.snapshot.flags, o.snapshot.flags);
        const std::int64_t d_mass =
            std::memcmp(&ref.stats.mass, &o.stats.mass, sizeof(double)) != 0 ? 1 : 0;
        const std::int64_t d_state = differing(ref.distributions, o.distributions) +
                                     differing(ref.mass, o.mass) + differing(ref.fill, o.fill) +
                                     differing(ref.excess, o.excess) +
                                     differing(ref.flags, o.flags);
        std::printf(
            "determinism drop_splash %d^3 %-6s %s excess, %d steps, %d vs 1 threads: differing "
            "values: fill "
            "%lld, density %lld, velocity %lld, flags %lld, stats mass %lld, lattice state %lld "
            "(bound 0 each); interface cells %lld; %.2f s vs %.2f s\n",
            cells, precision, excess_mass_name(excess), steps, thread_counts[k],
            static_cast<long long>(d_fill), static_cast<long long>(d_density),
            static_cast<long long>(d_velocity), static_cast<long long>(d_flags),
            static_cast<long long>(d_mass), static_cast<long long>(d_state),
            static_cast<long long>(o.stats.interface), o.seconds, ref.seconds);
        EXPECT_EQ(d_fill, 0);
        EXPECT_EQ(d_density, 0);
        EXPECT_EQ(d_velocity, 0);
        EXPECT_EQ(d_flags, 0);
        EXPECT_EQ(d_mass, 0);
        EXPECT_EQ(d_state, 0);
    }
}

TEST(Determinism, DropSplashFloatBitwiseEqualFor1And2And4Threads) {
    check_determinism<float>();
}

TEST(Determinism, DropSplashDoubleBitwiseEqualFor1And2And4Threads) {
    check_determinism<double>();
}

// The normal-weighted excess reads neighbours' fill for their normals while the gather runs;
// once the same pass also wrote fill, which raced (the OpenCL crossval found it, 1e-5 in fill).
TEST(Determinism, NormalExcessWeightsBitwiseEqualFor1And2And4Threads) {
    check_determinism<float>(ExcessMassModel::normal);
}

}  // namespace
}  // namespace lbmtrace
