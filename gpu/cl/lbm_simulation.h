#pragma once
// The OpenCL port of the simulation: the same scene stepped by the kernels of
// gpu/cl/kernels/lbm.cl, in float, with the step / stats / snapshot surface of
// lbm::Simulation<T>, so the commands drive either one.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/grid.h"
#include "common/planner.h"
#include "common/scene.h"
#include "common/simulation_types.h"
#include "common/vdb_io.h"
#include "gpu/cl/cl_gas_regions.h"
#include "gpu/cl/opencl_adapter.h"

namespace lbmtrace {
class CheckpointSections;
}

namespace lbmtrace::gpu {

/// D3Q19 free-surface LBM on an OpenCL device. The rasterised initial state and the plan are
/// shared with the reference (common/initial_state.h, common/planner.h: the contract of step 0);
/// the distributions, the tracked mass and every sweep after that are the port's own, on the
/// device except the labelling of gas regions for the bubble pressure model, which runs on the
/// host from the device's flags after each step.
class ClSimulation {
  public:
    /// `device` as for choose_opencl_device. Throws InputError when no device matches and
    /// std::runtime_error with the build log when the kernels do not compile.
    ClSimulation(const Scene& scene, const lbm::SimulationOptions& options,
                 const std::string& device = "");
    ~ClSimulation();
    ClSimulation(const ClSimulation&) = delete;
    ClSimulation& operator=(const ClSimulation&) = delete;

    /// One time step; throws InstabilityError naming the step, the cell and the values.
    void step() { advance(1); }
    /// `steps` time steps. Where the vector kernel runs (2, 4, 8 or 16 divides nx) and
    /// SimulationOptions::two_buffers is not set, the distributions are one buffer streamed in
    /// place (the reference's pattern, reference/lbm/stream_collide.h) in pairs of sweeps; with
    /// a free surface an interface pass before each sweep exchanges the mass (lbm.cl).
    /// After an odd count the state is left streamed; the readers below move the values back
    /// first, so what they read is the post-collision state as with two buffers, and a run
    /// stepped one step at a time settles only where it is read.
    void advance(int steps);
    /// Whether the distributions are one buffer streamed in place.
    bool in_place() const;
    /// Bytes of the device buffers that hold the state (as save_state writes them) and the
    /// settle buffer once allocated; per-row and per-region buffers included.
    std::size_t device_bytes() const;
    /// Waits until the device has done what was enqueued (for timing).
    void finish();

    std::int64_t steps_done() const;
    bool free_surface() const;
    bool with_force() const;
    const Scene& scene() const;
    const GridShape& shape() const;
    const SimulationPlan& plan() const;
    const ClDeviceInfo& device() const;
    /// Seconds the OpenCL compiler took for the kernels of this scene.
    double compile_seconds() const;

    /// Mass, cell counts and max |u| of the current state (copies the state to the host).
    lbm::SimulationStats stats() const;
    /// The current state as a snapshot (fill, density, velocity, flags, metadata).
    Snapshot snapshot() const;

    // Cell access in interior coordinates, for tests and probes (state copied once per step).
    std::uint8_t cell_type(int x, int y, int z) const;
    double density(int x, int y, int z) const;
    /// Physical velocity u = (j - F/2) / rho of the post-collision state.
    glm::dvec3 velocity(int x, int y, int z) const;
    double fill(int x, int y, int z) const;
    /// Interface: tracked mass; fluid: rho; gas and walls: 0.
    double mass(int x, int y, int z) const;
    /// Distribution i as a deviation from its weight w_i (as lbm::Simulation<T>), and setting
    /// it: the host copy is written to the device before the next step, with its periodic
    /// ghosts (for initial conditions the scene cannot state, such as a shear wave).
    double distribution(int i, int x, int y, int z) const;
    void set_distribution(int i, int x, int y, int z, double value);
    /// Cell types of the interior, x fastest (copies only the flags).
    std::vector<std::uint8_t> cell_types() const;
    /// The gas regions of the bubble pressure model after the last step (empty without it).
    const ClGasRegions& gas_regions() const;

    /// As lbm::Simulation<T>: every device buffer, the host's gas regions and the counters as
    /// checkpoint sections, and back into a simulation of the same scene on the same device,
    /// which then goes on bitwise as the saved one would. Sizes are checked (InputError).
    void save_state(CheckpointSections& out) const;
    void restore_state(const CheckpointSections& in);

  private:
    /// One time step's sweeps; in place, the state may be left streamed (the readers settle it).
    void sweep_step();
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lbmtrace::gpu
