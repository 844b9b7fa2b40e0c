#include "common/memory_estimate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/ray_log.h"

namespace lbmtrace {

namespace {

constexpr std::int64_t kib = 1024;
constexpr std::int64_t mib = kib * 1024;
constexpr std::int64_t gib = mib * 1024;
constexpr std::int64_t tib = gib * 1024;

// Per cell of a snapshot: fill, density, flags (4 bytes each) and velocity (12), dense; the
// velocity again as OpenVDB vectors; the grids themselves at worst as large as the dense fields.
constexpr std::int64_t snapshot_bytes_per_cell = 24 + 12 + 24;
// Per pixel: the tracer's double RGBA accumulator and the float RGBA image.
constexpr std::int64_t frame_bytes_per_pixel = 32;
// Per caustic texel: double RGB irradiance, and as much again while photons are splatted.
constexpr std::int64_t caustic_bytes_per_texel = 48;
// Photons are traced in waves (the reference: 256 blocks of 4096; OpenCL: launches of 2^20),
// so however many are emitted, at most 2^20 floor deposits (x, z and double RGB power) are held
// at once: memory does not grow with caustics.photons, only time does.
constexpr std::int64_t photons_in_flight = std::int64_t{1} << 20;
constexpr std::int64_t photon_deposit_bytes = 40;
// Per (y, z) row of the lattice, the reference's sparse fields (lbm::RowValues: a pointer each
// for the density and the excess mass, lbm::CompactRow) and the interface cells' density
// entries (x and the value, aligned, behind a block header of 8 B), taken as 4 a row: a surface
// crosses a row about twice (drop_splash at 128^3 holds 1.3 a row, a flat surface nx / ny); the
// excess mass's few entries are left out. And the next flags' pointer to the row
// (lbm::NextFlags; its open rows' bytes are counted per cell, lattice_bytes_per_cell).
constexpr std::int64_t row_bytes(int scalar_bytes) {
    const std::int64_t pointer = sizeof(void*);
    const std::int64_t entry = 2 * std::int64_t(scalar_bytes);  // int x padded to the value's size
    return 2 * pointer + (8 + 4 * entry) + pointer;
}

/// a * b, saturating at the largest int64 (a, b >= 0).
std::int64_t product(std::int64_t a, std::int64_t b) {
    if (a != 0 && b > std::numeric_limits<std::int64_t>::max() / a) {
        return std::numeric_limits<std::int64_t>::max();
    }
    return a * b;
}

std::int64_t interior_cells(const Scene& scene) {
    return std::int64_t(scene.cells.x) * scene.cells.y * scene.cells.z;
}

}  // namespace

std::int64_t lattice_bytes_per_cell(int scalar_bytes, bool moving_walls) {
    const std::int64_t distributions = 19 * scalar_bytes;   // one buffer, streamed in place
    const std::int64_t flags = 1 + (moving_walls ? 1 : 0);  // cell type, moving-wall face
    // mass and fill; the next flags, which hold the conversion marks too, counted for every cell
    // although only the active rows hold them (every row can be active: a surface across the
    // rows, as a dam break's front). (The interface cells' density and the excess mass are
    // held sparsely, per row: add_lattice.)
    const std::int64_t free_surface = 2 * scalar_bytes + 1;
    const std::int64_t gas_regions = 4 + 4;  // region index, and the labels of a relabelling
    return distributions + flags + free_surface + gas_regions;
}

std::string memory_text(std::int64_t bytes) {
    if (bytes >= tib) return fmt::format("{:.1f} TiB", double(bytes) / double(tib));
    if (bytes >= gib) return fmt::format("{:.1f} GiB", double(bytes) / double(gib));
    if (bytes >= mib) return fmt::format("{:.1f} MiB", double(bytes) / double(mib));
    if (bytes >= kib) return fmt::format("{:.1f} KiB", double(bytes) / double(kib));
    return fmt::format("{} bytes", bytes);
}

std::string MemoryEstimate::describe() const {
    std::string text;
    const auto part = [&](const char* name, std::int64_t bytes, const std::string& how) {
        if (bytes == 0) return;
        if (!text.empty()) text += " + ";
        text += fmt::format("{} {}{}", name, memory_text(bytes), how.empty() ? "" : " for " + how);
    };
    part("lattice", lattice, lattice_text);
    part("snapshot", snapshot, "");
    part("render", render, "");
    return text;
}

void add_lattice(MemoryEstimate& estimate, const Scene& scene, int scalar_bytes) {
    // The reference stores a one-cell ghost layer around the interior.
    const std::int64_t storage =
        std::int64_t(scene.cells.x + 2) * (scene.cells.y + 2) * (scene.cells.z + 2);
    const std::int64_t per_cell = lattice_bytes_per_cell(scalar_bytes, scene.moving_walls());
    const std::int64_t rows = std::int64_t(scene.cells.y) * scene.cells.z;
    estimate.lattice = product(storage, per_cell) + product(rows, row_bytes(scalar_bytes));
    estimate.lattice_text =
        fmt::format("{} x {} x {} storage cells x {} bytes + {} rows x {} bytes, {}",
                    scene.cells.x + 2, scene.cells.y + 2, scene.cells.z + 2, per_cell, rows,
                    row_bytes(scalar_bytes), scalar_bytes == 8 ? "double" : "float");
}

void add_snapshot(MemoryEstimate& estimate, const Scene& scene) {
    estimate.snapshot = product(interior_cells(scene), snapshot_bytes_per_cell);
}

void add_render(MemoryEstimate& estimate, const Scene& scene, const RenderSettings& settings,
                int scalar_bytes) {
    std::int64_t bytes = 0;
    // The volume, and the trace method's byte per dual cell (LiquidVolumeIntersector).
    if (settings.needs_liquid_tracing()) bytes += product(interior_cells(scene), scalar_bytes + 1);
    bytes += product(std::int64_t(settings.camera.width) * settings.camera.height,
                     frame_bytes_per_pixel);
    if (settings.caustics.enabled) {
        const std::int64_t side = settings.caustics.resolution;
        bytes += product(side * side, caustic_bytes_per_texel);
        bytes += std::min(settings.caustics.photons, photons_in_flight) * photon_deposit_bytes;
    }
    estimate.render = bytes;
}

std::int64_t available_memory() {
    std::ifstream meminfo("/proc/meminfo");
    std::string line;
    while (std::getline(meminfo, line)) {
        // "MemAvailable:   23456789 kB"
        if (line.rfind("MemAvailable:", 0) != 0) continue;
        std::istringstream fields(line.substr(13));
        std::int64_t kilobytes = -1;
        std::string unit;
        if (fields >> kilobytes >> unit && unit == "kB" && kilobytes >= 0) return kilobytes * kib;
        return -1;
    }
    return -1;
}

std::int64_t parse_memory_size(const std::string& text) {
    const auto refuse = [&](const std::string& why) {
        return InputError(
            fmt::format("--max-memory {}: {}; expected bytes, or a number with K, "
                        "M, G or T (powers of 1024), e.g. 512M or 8G",
                        text, why));
    };
    std::size_t end = 0;
    double number = 0.0;
    try {
        number = std::stod(text, &end);
    } catch (const std::exception&) {
        throw refuse("not a number");
    }
    std::string suffix = text.substr(end);
    for (char& c : suffix) c = char(std::toupper(static_cast<unsigned char>(c)));
    if (suffix.size() > 1 && (suffix.substr(1) == "IB" || suffix.substr(1) == "B")) {
        suffix = suffix.substr(0, 1);
    }
    std::int64_t unit = 1;
    if (suffix == "K") {
        unit = kib;
    } else if (suffix == "M") {
        unit = mib;
    } else if (suffix == "G") {
        unit = gib;
    } else if (suffix == "T") {
        unit = tib;
    } else if (!suffix.empty() && suffix != "B") {
        throw refuse(fmt::format("unknown unit '{}'", text.substr(end)));
    }
    const double bytes = number * double(unit);
    // Below 1 MiB nothing runs at all; beyond 2^62 bytes is no machine.
    if (!std::isfinite(bytes) || bytes < double(mib) || bytes > 0x1p62) {
        throw refuse("out of range (1 MiB to 4 EiB)");
    }
    return std::int64_t(bytes);
}

MemoryLimit memory_limit(std::int64_t max_memory) {
    const std::int64_t available = available_memory();
    MemoryLimit limit{max_memory, "--max-memory"};
    if (available >= 0 && (limit.bytes == 0 || available < limit.bytes)) {
        limit = {available, "available (MemAvailable in /proc/meminfo)"};
    }
    return limit;
}

void check_memory(const Scene& scene, const MemoryEstimate& estimate, std::int64_t max_memory) {
    const MemoryLimit limit = memory_limit(max_memory);
    if (limit.bytes == 0 || estimate.total() <= limit.bytes) return;
    const std::string source = scene.file.empty() ? scene.name : scene.file.string();
    throw InputError(fmt::format(
        "{}: /domain/cells: [{},{},{}] needs about {} ({}), more than "
        "the {} {}; expected a run that fits (fewer cells, float "
        "precision, a smaller frame)",
        source, scene.cells.x, scene.cells.y, scene.cells.z, memory_text(estimate.total()),
        estimate.describe(), memory_text(limit.bytes), limit.source));
}

std::int64_t ray_log_bytes_per_event() {
    // The event, up to twice more while the vector doubles, and a formatted line of at most
    // about 512 bytes (a dual cell's eight corner values are the longest).
    return 3 * std::int64_t(sizeof(RayEvent)) + 512;
}

std::size_t ray_log_capacity(const MemoryEstimate& estimate, const MemoryLimit& limit) {
    if (limit.bytes == 0) return std::numeric_limits<std::size_t>::max();
    const std::int64_t left = std::max<std::int64_t>(0, limit.bytes - estimate.total());
    return std::size_t(std::max<std::int64_t>(1, left / ray_log_bytes_per_event()));
}

}  // namespace lbmtrace
