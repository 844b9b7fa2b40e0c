// Simulation<T>::save_state and restore_state: the checkpoint of the reference simulation.
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "common/checkpoint_file.h"
#include "common/errors.h"
#include "reference/lbm/simulation.h"

namespace lbmtrace::lbm {

namespace {

/// Calls visit(name, vector, grid_sized) for every evolving field of the lattice held as a
/// vector. Fields set up from the scene alone (periodic axes, wall velocities and faces, the
/// atmosphere face) are rebuilt by the constructor; the per-region bubble vectors change size as
/// regions split and merge. The density and the excess mass (held sparsely) are saved by the
/// callers, dense, and so are the next flags, which between steps are the flags.
template <class State, class Visit>
void for_each_field(State& s, Visit&& visit) {
    visit("distributions_0", s.distributions[0], true);
    visit("distributions_1", s.distributions[1], true);
    visit("flags", s.flags, true);
    visit("mass", s.mass, true);
    visit("fill", s.fill, true);
    visit("active_rows", s.active_rows, true);
    visit("bubble", s.bubble, true);
    visit("bubble_amount", s.bubble_amount, false);
    visit("bubble_volume", s.bubble_volume, false);
    visit("bubble_rho", s.bubble_rho, false);
}

}  // namespace

template <class T>
void Simulation<T>::save_state(CheckpointSections& out) const {
    settle();
    for_each_field(state_, [&](const char* name, const auto& field, bool) {
        out.put_vector(std::string("lattice.") + name, field);
    });
    // Format 3 holds the next flags dense; between steps they are the flags (no row open).
    out.put_vector("lattice.next_flags",
                   free_surface_ ? state_.flags : std::vector<std::uint8_t>{});
    out.put_vector("lattice.rho", state_.rho.dense());
    out.put_vector("lattice.excess", state_.excess.dense());
    out.put_value<std::int32_t>("lattice.current", state_.current);
    out.put_value<std::int64_t>("simulation.step", step_);
    out.put_value<std::int64_t>("simulation.clamped", clamped_);
    out.put_value<std::int64_t>("simulation.implausible_steps", implausible_steps_);
    out.put_value<double>("simulation.initial_mass", initial_mass_);
}

template <class T>
void Simulation<T>::restore_state(const CheckpointSections& in) {
    for_each_field(state_, [&](const char* name, auto& field, bool grid_sized) {
        using Value = typename std::decay_t<decltype(field)>::value_type;
        field = in.get_vector<Value>(std::string("lattice.") + name,
                                     grid_sized ? std::int64_t(field.size()) : -1);
    });
    const std::int64_t sparse_size = free_surface_ ? state_.shape.storage_cells() : 0;
    // The next flags are the flags between steps (the periodic ghosts of older checkpoints' may
    // lag behind, and no step reads those): checked for size, not kept.
    (void)in.get_vector<std::uint8_t>("lattice.next_flags", sparse_size);
    // The interface cells' density: what other cells hold was never read (older checkpoints
    // kept the last value of cells that converted), so it is not checked.
    const std::vector<T> rho = in.get_vector<T>("lattice.rho", sparse_size);
    if (free_surface_) assign_interface_density(state_, rho);
    const std::vector<T> excess = in.get_vector<T>("lattice.excess", sparse_size);
    if (!state_.excess.assign_dense(excess))
        throw InputError(fmt::format(
            "checkpoint {}: lattice.excess holds excess mass in ghost cells (only interior cells "
            "hold any)",
            in.source));
    const auto current = in.get_value<std::int32_t>("lattice.current");
    if (current != 0 && current != 1)
        throw InputError(fmt::format("checkpoint {}: lattice.current is {}, expected 0 or 1",
                                     in.source, current));
    if (state_.in_place && current != 0)
        throw InputError(fmt::format(
            "checkpoint {}: lattice.current is {}, expected 0 (one buffer, streamed in place)",
            in.source, current));
    state_.current = current;
    state_.streamed = false;  // save_state settles
    step_ = in.get_value<std::int64_t>("simulation.step");
    clamped_ = in.get_value<std::int64_t>("simulation.clamped");
    implausible_steps_ = in.get_value<std::int64_t>("simulation.implausible_steps");
    initial_mass_ = in.get_value<double>("simulation.initial_mass");
}

template void Simulation<float>::save_state(CheckpointSections&) const;
template void Simulation<double>::save_state(CheckpointSections&) const;
template void Simulation<float>::restore_state(const CheckpointSections&);
template void Simulation<double>::restore_state(const CheckpointSections&);

}  // namespace lbmtrace::lbm
