#pragma once
// What a run will hold in memory, estimated from the scene before anything is allocated, and
// the check that refuses a run that cannot fit (exit 2 naming both figures) instead of dying
// of std::bad_alloc after seconds of allocation.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/render_settings.h"
#include "common/scene.h"

namespace lbmtrace {

/// Bytes at the peak of a run, by part; a part the run does not have is 0.
struct MemoryEstimate {
    std::int64_t lattice = 0;   ///< the CPU reference's lattice state
    std::int64_t snapshot = 0;  ///< one snapshot, dense and as the OpenVDB grids written from it
    std::int64_t render = 0;    ///< the tracer's volume, the frame and the caustic map
    std::string lattice_text;   ///< how the lattice figure was made, for the message

    std::int64_t total() const { return lattice + snapshot + render; }
    /// "lattice 618.6 GiB (...) + snapshot 96.6 GiB + render 6.4 MiB"
    std::string describe() const;
};

/// Bytes per storage cell (interior and ghost layer) of the reference lattice with scalars of
/// `scalar_bytes` (4 or 8): one set of 19 distributions (streamed in place; only
/// SimulationOptions::two_buffers, a benchmark's and the tests' choice, holds two), flags, the
/// wall faces (only where a wall moves), the free-surface fields (the excess mass aside: it is held per row, for the few
/// cells that hold any) and the gas-region labels (counted whether or not the scene needs them,
/// so the figure is an upper bound).
std::int64_t lattice_bytes_per_cell(int scalar_bytes, bool moving_walls);

/// The reference lattice of `scene` in float (4) or double (8).
void add_lattice(MemoryEstimate& estimate, const Scene& scene, int scalar_bytes);
/// One snapshot of `scene`: its dense fields (24 bytes per cell), the velocity copy
/// write_snapshot makes, and the OpenVDB grids at worst as large as the dense fields.
void add_snapshot(MemoryEstimate& estimate, const Scene& scene);
/// The tracer in `scalar_bytes` precision: the volume (one value per cell), the frame (an
/// accumulator and the image, 32 bytes per pixel), the caustic map (48 bytes per texel) and the
/// photons in flight while it is built (at most 2^20 of 40 bytes, whatever the photon count).
void add_render(MemoryEstimate& estimate, const Scene& scene, const RenderSettings& settings,
                int scalar_bytes);

/// MemAvailable of /proc/meminfo in bytes, or -1 where it cannot be read.
std::int64_t available_memory();

/// "--max-memory" text: bytes, or a number with K, M, G or T (powers of 1024, an optional "iB"
/// or "B" after it), e.g. "512M", "1.5GiB". InputError for anything else or a value below 1 MiB.
std::int64_t parse_memory_size(const std::string& text);

/// The memory a run may use: `max_memory` (bytes; 0: not given) or the available memory,
/// whichever is less; bytes 0 where neither is known.
struct MemoryLimit {
    std::int64_t bytes = 0;
    std::string source;  ///< "--max-memory" or "available (MemAvailable in /proc/meminfo)"
};
MemoryLimit memory_limit(std::int64_t max_memory);

/// Refuses (InputError) a run whose estimate exceeds `max_memory` (bytes; 0: not given) or the
/// available memory, naming the scene file, its cells, both figures and where the limit came
/// from.
void check_memory(const Scene& scene, const MemoryEstimate& estimate, std::int64_t max_memory);

/// Bytes one event of a single-ray log holds at the peak of `lbmtrace ray`: the event, twice
/// more while its vector grows, and its printed line.
std::int64_t ray_log_bytes_per_event();

/// How many events a single-ray log may hold after `estimate` (the scene's volume and tracer)
/// within `limit`; at least 1. No limit known: the largest size_t.
std::size_t ray_log_capacity(const MemoryEstimate& estimate, const MemoryLimit& limit);

/// Bytes as people read them: "618.6 GiB", "512 MiB", "900 bytes".
std::string memory_text(std::int64_t bytes);

}  // namespace lbmtrace
