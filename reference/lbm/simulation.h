#pragma once
// The reference free-surface LBM: one scene, one scalar type, stepped on the CPU with TBB.
// A time step is the list of its sweeps (stream_collide, then on the free-surface path
// convert_and_redistribute); the result is bitwise the same for any thread count.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/planner.h"
#include "common/scene.h"
#include "common/simulation_types.h"
#include "common/vdb_io.h"
#include "reference/lbm/collision.h"
#include "reference/lbm/lattice_state.h"
#include "reference/lbm/stream_collide.h"

namespace lbmtrace {
class CheckpointSections;
}

namespace lbmtrace::lbm {

template <class T>
class Simulation {
  public:
    explicit Simulation(const Scene& scene, const SimulationOptions& options = {});

    /// One time step; throws InstabilityError naming the step, the cell and the values.
    void step() { advance(1); }
    /// `steps` time steps. In place they run as pairs of sweeps; after an odd number the state
    /// is left streamed, and every reader below settles it first (settle_in_place), so what
    /// they read is always the post-collision state, and a run stepped one step at a time
    /// settles only where it is read. So the readers are not safe to call from two threads at
    /// once.
    void advance(int steps);
    /// Whether the distributions are one buffer streamed in place (SimulationOptions::two_buffers).
    bool in_place() const { return state_.in_place; }

    std::int64_t steps_done() const { return step_; }
    /// Steps in which some cell left the plausible range (see SimulationOptions::strict).
    std::int64_t implausible_steps() const { return implausible_steps_; }
    /// True when the scene holds gas and the free-surface sweeps run.
    bool free_surface() const { return free_surface_; }
    bool with_force() const { return with_force_; }
    const Scene& scene() const { return scene_; }
    const GridShape& shape() const { return state_.shape; }
    /// The stages this scene needs and the ones it leaves out (what --verbose lists).
    const SimulationPlan& plan() const { return plan_; }

    /// Mass, cell counts and max |u| of the current state (one pass over the grid).
    SimulationStats stats() const;
    /// The current state as a snapshot (fill, density, velocity, flags, metadata).
    Snapshot snapshot() const;

    // Cell access in interior coordinates, for tests and probes.
    std::uint8_t cell_type(int x, int y, int z) const;
    double density(int x, int y, int z) const;
    /// Physical velocity u = (j - F/2) / rho of the post-collision state.
    glm::dvec3 velocity(int x, int y, int z) const;
    double fill(int x, int y, int z) const;
    /// Interface: tracked mass; fluid: rho; gas and walls: 0.
    double mass(int x, int y, int z) const;
    double distribution(int i, int x, int y, int z) const;
    void set_distribution(int i, int x, int y, int z, double value);
    const LatticeState<T>& state() const {
        settle();
        return state_;
    }

    /// Everything that evolves (the distribution buffers, flags, free-surface fields, bubbles,
    /// the step and the counters) as checkpoint sections; restore_state puts it back into a
    /// simulation built from the same scene, which then goes on bitwise as the saved one would.
    /// Every grid section must have this scene's size (InputError naming it otherwise).
    void save_state(CheckpointSections& out) const;
    void restore_state(const CheckpointSections& in);

  private:
    /// One time step's sweeps; in place, the state may be left streamed.
    void sweep_step();
    /// Settles an in-place state left streamed; what it represents does not change.
    void settle() const { settle_in_place(state_); }
    [[noreturn]] void report_instability() const;
    /// The first liquid cell outside the plausible range, as a message naming step and values.
    std::string describe_implausible() const;

    Scene scene_;
    SimulationOptions options_;
    mutable LatticeState<T> state_;  ///< mutable: readers settle it (advance)
    CollisionParams<T> params_;
    SimulationPlan plan_;
    bool has_liquid_ = false;
    bool free_surface_ = false;
    bool with_force_ = false;
    std::int64_t step_ = 0;
    std::int64_t clamped_ = 0;
    std::int64_t implausible_steps_ = 0;
    double initial_mass_ = 0;
};

extern template class Simulation<float>;
extern template class Simulation<double>;

}  // namespace lbmtrace::lbm
