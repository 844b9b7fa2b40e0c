#pragma once
// Storage of the lattice: structure of arrays with a one-cell ghost layer, the distributions
// (two buffers for pull streaming, or one streamed in place), flags and the free-surface fields.
#include <algorithm>
#include <array>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/cell_flags.h"
#include "common/grid.h"
#include "common/lattice.h"

namespace lbmtrace::lbm {

/// A vector of trivially copyable values behind one pointer: its size and capacity live on the
/// heap in front of the values, and a row that never held any holds no block at all. RowValues
/// keeps one per row, most of them empty: 8 B a row where a std::vector takes 24.
template <class V>
class CompactRow {
    static_assert(std::is_trivially_copyable_v<V>);

  public:
    CompactRow() = default;
    CompactRow(const CompactRow& other) {
        if (other.empty()) return;
        grow(other.size());
        std::memcpy(data(), other.data(), other.size() * sizeof(V));
        header().size = other.header().size;
    }
    CompactRow(CompactRow&& other) noexcept : block_(std::exchange(other.block_, nullptr)) {}
    CompactRow& operator=(CompactRow other) noexcept {
        std::swap(block_, other.block_);
        return *this;
    }
    ~CompactRow() { std::free(block_); }

    std::size_t size() const { return block_ ? header().size : 0; }
    std::size_t capacity() const { return block_ ? header().capacity : 0; }
    bool empty() const { return size() == 0; }
    V* begin() { return data(); }
    V* end() { return data() + size(); }
    const V* begin() const { return data(); }
    const V* end() const { return data() + size(); }
    V& operator[](std::size_t i) { return data()[i]; }
    const V& operator[](std::size_t i) const { return data()[i]; }
    void clear() {
        if (block_) header().size = 0;
    }
    void push_back(const V& v) { insert(end(), v); }
    /// Inserts v before `at` and returns where it is.
    V* insert(V* at, const V& v) {
        const std::size_t i = std::size_t(at - begin()), n = size();
        if (n == capacity()) grow(std::max<std::size_t>(4, 2 * n));
        V* values = data();
        std::memmove(values + i + 1, values + i, (n - i) * sizeof(V));
        values[i] = v;
        ++header().size;
        return values + i;
    }
    /// Removes [first, last) and returns where the values after it now start.
    V* erase(V* first, V* last) {
        if (first == last) return first;  // an empty row has no block to move in
        const std::size_t n = std::size_t(last - first);
        std::memmove(first, last, std::size_t(end() - last) * sizeof(V));
        if (block_) header().size -= std::uint32_t(n);
        return first;
    }
    /// The heap bytes held: the block's header and its capacity.
    std::size_t heap_bytes() const { return block_ ? values_at + capacity() * sizeof(V) : 0; }

  private:
    struct Header {
        std::uint32_t size, capacity;
    };
    static constexpr std::size_t values_at =
        (sizeof(Header) + alignof(V) - 1) / alignof(V) * alignof(V);
    Header& header() { return *reinterpret_cast<Header*>(block_); }
    const Header& header() const { return *reinterpret_cast<const Header*>(block_); }
    V* data() { return block_ ? reinterpret_cast<V*>(block_ + values_at) : nullptr; }
    const V* data() const {
        return block_ ? reinterpret_cast<const V*>(block_ + values_at) : nullptr;
    }
    void grow(std::size_t capacity) {
        if (capacity > std::numeric_limits<std::uint32_t>::max()) throw std::bad_alloc();
        const std::uint32_t size = std::uint32_t(this->size());
        void* block = std::realloc(block_, values_at + capacity * sizeof(V));
        if (!block) throw std::bad_alloc();
        block_ = static_cast<char*>(block);
        header() = Header{size, std::uint32_t(capacity)};
    }
    char* block_ = nullptr;
};

/// A per-cell value that few cells hold, kept per (y, z) row as (x, value) pairs in x order
/// instead of 4 or 8 B on every cell; a cell that holds none reads 0. Ghost cells hold none. A
/// row is written only by the task that sweeps it, and rows are read while no task writes them
/// (free_surface.cpp, stream_collide.cpp), as the dense fields they replaced were. The free
/// surface holds two: the excess mass (Thuerey 2007) of the cells that converted in the step,
/// until its end, and of the rare ones with no taker; and the density of the interface cells
/// from the step's collision, which the conversion reads.
template <class T>
class RowValues {
  public:
    struct Held {
        int x;
        T value;
    };
    using Row = CompactRow<Held>;

    /// No cell holds any.
    void reset(const GridShape& shape) {
        shape_ = shape;
        rows_.assign(std::size_t(shape.ny) * std::size_t(shape.nz), Row{});
    }
    const Row& row(int y, int z) const { return rows_[row_index(y, z)]; }
    /// The row for its sweep to rewrite (kept in x order, one entry per x).
    Row& row(int y, int z) { return rows_[row_index(y, z)]; }
    /// The value interior cell (x, y, z) holds; 0 where it holds none.
    T at(int x, int y, int z) const {
        const Row& r = row(y, z);
        const auto it = find(r, x);
        return it != r.end() && it->x == x ? it->value : T(0);
    }
    /// The same for any coordinates: 0 outside the interior.
    T at_any(int x, int y, int z) const { return shape_.inside(x, y, z) ? at(x, y, z) : T(0); }
    /// Adds `amount` to what (x, y, z) holds: at(x, y, z) + amount, as a dense field's +=
    /// (from +0 where it held none, as the dense field started).
    void add(int x, int y, int z, T amount) { slot(x, y, z) += amount; }
    /// (x, y, z) holds `value` from now on, as a dense field's =.
    void set(int x, int y, int z, T value) { slot(x, y, z) = value; }
    /// Drops the row's entries where `drop(x, value)` is true.
    template <class Drop>
    void drop_if(int y, int z, Drop&& drop) {
        Row& r = row(y, z);
        r.erase(
            std::remove_if(r.begin(), r.end(), [&](const Held& h) { return drop(h.x, h.value); }),
            r.end());
    }
    /// Whether any cell of the row holds a non-zero value.
    bool row_holds_any(int y, int z) const {
        for (const Held& h : row(y, z))
            if (h.value != T(0)) return true;
        return false;
    }
    /// Every storage cell's value (ghost cells 0): the checkpoint's and the tests' view.
    std::vector<T> dense() const {
        if (rows_.empty()) return {};  // the plain path holds no such field at all
        std::vector<T> out(std::size_t(shape_.storage_cells()), T(0));
        for (int z = 0; z < shape_.nz; ++z)
            for (int y = 0; y < shape_.ny; ++y)
                for (const Held& h : row(y, z)) out[std::size_t(shape_.index(h.x, y, z))] = h.value;
        return out;
    }
    /// The interior cells that `keep(cell index)` names take their values (0 included);
    /// every other cell holds none.
    template <class Keep>
    void assign_where(const std::vector<T>& values, Keep&& keep) {
        reset(shape_);
        for (int z = 0; z < shape_.nz; ++z)
            for (int y = 0; y < shape_.ny; ++y)
                for (int x = 0; x < shape_.nx; ++x) {
                    const std::int64_t cell = shape_.index(x, y, z);
                    if (keep(cell)) row(y, z).push_back(Held{x, values[std::size_t(cell)]});
                }
    }
    /// The reverse of dense(), each non-zero value held; false (and nothing held) if a ghost
    /// cell holds any.
    bool assign_dense(const std::vector<T>& values) {
        assign_where(values, [&](std::int64_t cell) { return values[cell] != T(0); });
        std::size_t nonzero = 0;
        for (const T v : values) nonzero += v != T(0);
        if (nonzero != entries()) {
            reset(shape_);
            return false;
        }
        return true;
    }
    /// Cells that hold an entry (0 included).
    std::size_t entries() const {
        std::size_t n = 0;
        for (const Row& r : rows_) n += r.size();
        return n;
    }
    /// Bytes held: the row headers and their blocks (header and capacity).
    std::size_t bytes() const {
        std::size_t b = rows_.capacity() * sizeof(Row);
        for (const Row& r : rows_) b += r.heap_bytes();
        return b;
    }

  private:
    std::size_t row_index(int y, int z) const {
        return std::size_t(y) + std::size_t(shape_.ny) * std::size_t(z);
    }
    template <class R>
    static auto find(R& r, int x) {
        return std::lower_bound(r.begin(), r.end(), x,
                                [](const Held& h, int key) { return h.x < key; });
    }
    /// The value (x, y, z) holds, an entry of +0 inserted in x order where it held none.
    T& slot(int x, int y, int z) {
        Row& r = row(y, z);
        auto it = find(r, x);
        if (it == r.end() || it->x != x) it = r.insert(it, Held{x, T(0)});
        return it->value;
    }
    GridShape shape_;
    std::vector<Row> rows_;
};

/// The flags after a step's conversions, held for the rows the conversion sweeps visit (the
/// active rows) alone: a cell of any other row keeps its type through the step, so its next
/// flags are its flags. open() gives each active row bytes of its own at the start of the
/// conversion (its interior for the marking sweep to write, its ghost ends copied from the
/// flags), finish_conversion copies them into the flags; between steps no row is open. 1 B for
/// each cell of an active row (drop_splash at 128^3: 8% of the rows) and a pointer per storage
/// row, instead of 1 B for every storage cell. Every storage row has a pointer, to its open
/// bytes or else to its flags, so a neighbour's next flags are one lookup, with no branch.
class NextFlags {
  public:
    /// Opens the rows that `active` (a byte per interior row, y + ny z) names; every other row
    /// reads its flags (which must not move or change until close()).
    void open(const GridShape& shape, const std::vector<std::uint8_t>& active,
              const std::vector<std::uint8_t>& flags) {
        shape_ = shape;
        const std::size_t sx = std::size_t(shape.sx());
        std::size_t open_rows = 0;
        for (const std::uint8_t a : active) open_rows += a != 0;
        pool_.resize(open_rows * sx);
        rows_.resize(std::size_t(shape.sy() * shape.sz()));
        std::size_t next = 0;
        for (int z = -1; z <= shape.nz; ++z)
            for (int y = -1; y <= shape.ny; ++y) {
                const std::uint8_t* own = flags.data() + shape.index(-1, y, z);
                const bool interior = y >= 0 && z >= 0 && y < shape.ny && z < shape.nz;
                std::uint8_t* row = const_cast<std::uint8_t*>(own);
                if (interior && active[std::size_t(y) + std::size_t(shape.ny) * std::size_t(z)]) {
                    row = pool_.data() + sx * next++;
                    row[0] = own[0];  // the ghost ends: walls, or copies of periodic cells
                    row[sx - 1] = own[sx - 1];
                }
                rows_[storage_row_index(y, z)] = row;
            }
        open_ = true;
    }
    /// Closes every row (the bytes' capacity is kept for the next step).
    void close() { open_ = false; }
    bool is_open() const { return open_; }
    /// Storage row (y, z)'s next flags (-1 <= y <= ny, -1 <= z <= nz), from its ghost cell x = -1
    /// on: the open row's bytes or the flags. Only while open.
    const std::uint8_t* storage_row(int y, int z) const { return rows_[storage_row_index(y, z)]; }
    /// An open row's bytes from x = 0 on, to write.
    std::uint8_t* row(int y, int z) {
        std::uint8_t* r = rows_[storage_row_index(y, z)];
        assert(r >= pool_.data() && r < pool_.data() + pool_.size());
        return r + 1;
    }
    const std::uint8_t* row(int y, int z) const { return storage_row(y, z) + 1; }
    /// Bytes held: the row pointers and the open rows' bytes (their capacity).
    std::size_t bytes() const {
        return rows_.capacity() * sizeof(std::uint8_t*) + pool_.capacity();
    }

  private:
    std::size_t storage_row_index(int y, int z) const {
        return std::size_t(y + 1) + std::size_t(shape_.sy()) * std::size_t(z + 1);
    }
    GridShape shape_;
    std::vector<std::uint8_t*> rows_;  ///< per storage row, y fastest
    std::vector<std::uint8_t> pool_;   ///< the open rows, sx bytes each
    bool open_ = false;
};

template <class T>
struct LatticeState {
    GridShape shape;
    std::array<bool, 3> periodic{};
    /// Moving-wall velocity per face (x-, x+, y-, y+, z-, z+); zero for resting walls.
    std::array<std::array<T, 3>, 6> wall_velocity{};

    std::vector<T> distributions[2];  ///< 19 direction-major blocks of storage_cells values
    int current = 0;                  ///< buffer holding the post-collision state of this step
    /// One buffer, streamed in place (the AA pattern: stream_collide.h); distributions[1] stays
    /// empty and `current` 0.
    bool in_place = false;
    /// In place, between two sweeps of a pair: the buffer holds each direction already streamed
    /// (slot opp(i) of cell x + e_i holds the post-collision f_i of x), not the canonical
    /// post-collision state that f() describes. settle_in_place() turns it back.
    bool streamed = false;
    std::vector<std::uint8_t> flags;  ///< CellType | near_wall
    /// Ghost cells: face index + 1 of a moving wall, else 0; empty where no wall moves (only the
    /// moving-wall term of the per-cell stream path reads it).
    std::vector<std::uint8_t> wall_face;
    bool moving_walls = false;  ///< some face is a moving wall (from the scene)

    // Free-surface fields (empty on the plain path).
    std::vector<T> mass;  ///< interface cells: liquid mass; fluid cells carry rho instead
    std::vector<T> fill;  ///< fill level eps in [0, 1]
    /// Interface cells (exactly those, between steps and through the sweep): the density from
    /// their last collision, or their conversion's start. Read by the conversion, in the step.
    RowValues<T> rho;
    RowValues<T> excess;  ///< excess mass held by converted cells and cells with no taker
    /// The flags after this step's conversions, in the active rows; from the marking sweep to
    /// the end of the conversion, the cell's conversion mark in bits 5-6 too (free_surface.cpp).
    NextFlags next_flags;
    /// Per (y, z) row, index y + ny z: rows that hold interface cells or held excess mass, and
    /// their neighbour rows; the conversion sweeps visit only these.
    std::vector<std::uint8_t> active_rows;
    /// Interface cells with no fluid neighbour in the last streaming sweep, in index order, with
    /// their post-collision distributions from before it: the droplet cells that hand liquid to
    /// gas, and what their receivers need in the conversion sweep after the sweep has
    /// overwritten it in place (stream_collide.cpp). Few cells, so not counted in cell_bytes().
    std::vector<std::pair<std::int64_t, std::array<T, 19>>> droplets;

    // Gas regions (connected gas cells), labelled at the start and, with the bubble pressure
    // model, after every step. Each region is an ideal gas: rho_G = amount / volume.
    bool bubble_pressure = false;
    /// Face open to the outside air (0..5), or -1: gas regions touching it are the atmosphere.
    int atmosphere_face = -1;
    std::vector<std::int32_t>
        bubble;  ///< gas cells: index of their region, else -1 (bubble model only)
    std::vector<double> bubble_amount;  ///< per region: rho_G times volume
    std::vector<double> bubble_volume;  ///< per region: gas cells
    std::vector<T> bubble_rho;          ///< per region: the gas density

    std::int64_t cells() const { return shape.storage_cells(); }
    /// Bytes the state holds in its per-cell arrays (both distribution buffers, flags and the
    /// free-surface fields), ghost layer included; per-region bubble data left out.
    /// The sparse density, excess mass and next flags count what they hold at the time (row
    /// headers and entries, the capacity of the open rows' bytes).
    std::size_t cell_bytes() const {
        std::size_t bytes = 0;
        const auto add = [&](const auto& v) { bytes += v.size() * sizeof(v[0]); };
        add(distributions[0]);
        add(distributions[1]);
        add(flags);
        add(wall_face);
        add(mass);
        add(fill);
        bytes += rho.bytes() + excess.bytes();
        bytes += next_flags.bytes();
        add(bubble);
        return bytes;
    }
    T* f(int buffer, int i) { return distributions[buffer].data() + i * cells(); }
    const T* f(int buffer, int i) const { return distributions[buffer].data() + i * cells(); }
    /// Storage offset of the neighbour in direction i.
    std::int64_t offset(int i) const {
        const auto& e = d3q19::e[i];
        return shape.offset(e[0], e[1], e[2]);
    }
    /// All 19, for loops over cells that would compute them again for every cell.
    std::array<std::int64_t, 19> offsets() const {
        std::array<std::int64_t, 19> all;
        for (int i = 0; i < d3q19::q; ++i) all[i] = offset(i);
        return all;
    }
};

/// The density of every interior interface cell from `dense` (storage cells), the rest holding
/// none: what LatticeState::rho keeps (the initial state, a checkpoint's dense field).
template <class T>
void assign_interface_density(LatticeState<T>& state, const std::vector<T>& dense) {
    state.rho.reset(state.shape);
    state.rho.assign_where(dense, [&](std::int64_t cell) {
        return (state.flags[cell] & cell_type_mask) == cell_interface;
    });
}

/// Density of the gas in a gas cell: its region's with the bubble model, 1 otherwise.
template <class T>
T gas_density(const LatticeState<T>& state, std::int64_t cell) {
    return state.bubble_pressure ? state.bubble_rho[state.bubble[cell]] : T(1);
}

/// Whether a cell has a fluid cell among its 18 neighbours. An interface cell without one
/// belongs to a droplet, film or spray of interface cells only, which the mass exchange between
/// liquid cells alone cannot move (see gas_outflow in stream_collide.cpp).
template <class T>
bool has_fluid_neighbour(const LatticeState<T>& state, std::int64_t cell) {
    for (int i = 1; i < d3q19::q; ++i)
        if ((state.flags[cell + state.offset(i)] & cell_type_mask) == cell_fluid) return true;
    return false;
}

}  // namespace lbmtrace::lbm
