// The free surface's sparse per-row fields (lbm::RowValues: the excess mass and the interface
// cells' density): what the dense fields they replaced did, cell by cell, and their dense views
// for checkpoints; the rows they are held in (lbm::CompactRow), and the next flags held for the
// open rows alone (lbm::NextFlags).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "reference/lbm/lattice_state.h"

namespace lbmtrace {
namespace {

GridShape shape() {
    GridShape s;
    s.nx = 6;
    s.ny = 4;
    s.nz = 3;
    return s;
}

TEST(RowValues, AddsAsTheDenseFieldDidAndReadsZeroElsewhere) {
    lbm::RowValues<float> excess;
    excess.reset(shape());
    EXPECT_EQ(excess.at(2, 1, 1), 0.0f);
    EXPECT_FALSE(excess.row_holds_any(1, 1));
    excess.add(4, 1, 1, 0.25f);
    excess.add(2, 1, 1, -0.5f);  // inserted before x = 4: the row stays in x order
    excess.add(4, 1, 1, 0.125f);
    EXPECT_EQ(excess.at(4, 1, 1), 0.375f);
    EXPECT_EQ(excess.at(2, 1, 1), -0.5f);
    EXPECT_EQ(excess.at(3, 1, 1), 0.0f);
    EXPECT_EQ(excess.at(4, 2, 1), 0.0f);  // another row
    ASSERT_EQ(excess.row(1, 1).size(), 2u);
    EXPECT_EQ(excess.row(1, 1)[0].x, 2);
    EXPECT_EQ(excess.row(1, 1)[1].x, 4);
    // The dense field started at +0, so a first -0 made +0 there: the same here.
    excess.add(0, 0, 0, -0.0f);
    EXPECT_FALSE(std::signbit(excess.at(0, 0, 0)));
    // Ghost cells (outside the interior) hold none.
    EXPECT_EQ(excess.at_any(-1, 1, 1), 0.0f);
    EXPECT_EQ(excess.at_any(6, 1, 1), 0.0f);
    EXPECT_EQ(excess.at_any(4, 1, 1), 0.375f);
}

TEST(RowValues, DropsWhatThePredicateNames) {
    lbm::RowValues<double> excess;
    excess.reset(shape());
    excess.add(1, 2, 0, 0.5);
    excess.add(3, 2, 0, 0.0);  // held, but 0: the same as none
    excess.add(5, 2, 0, 2.0);
    EXPECT_TRUE(excess.row_holds_any(2, 0));
    excess.drop_if(2, 0, [](int x, double) { return x == 1; });
    ASSERT_EQ(excess.row(2, 0).size(), 2u);  // the 0 stays until a predicate names it
    excess.drop_if(2, 0, [](int, double amount) { return amount == 0; });
    ASSERT_EQ(excess.row(2, 0).size(), 1u);
    EXPECT_EQ(excess.row(2, 0)[0].x, 5);
    EXPECT_EQ(excess.at(1, 2, 0), 0.0);
    excess.drop_if(2, 0, [](int, double amount) { return amount > 1; });
    EXPECT_FALSE(excess.row_holds_any(2, 0));
    EXPECT_EQ(excess.entries(), 0u);
}

TEST(RowValues, DenseViewRoundTripsAndRefusesGhostCells) {
    const GridShape s = shape();
    lbm::RowValues<float> excess;
    excess.reset(s);
    excess.add(0, 0, 0, 1.5f);
    excess.add(5, 3, 2, -2.0f);
    excess.add(3, 1, 2, 0.75f);
    const std::vector<float> dense = excess.dense();
    ASSERT_EQ(std::int64_t(dense.size()), s.storage_cells());
    EXPECT_EQ(dense[std::size_t(s.index(5, 3, 2))], -2.0f);
    int nonzero = 0;
    for (const float v : dense) nonzero += v != 0.0f;
    EXPECT_EQ(nonzero, 3);

    lbm::RowValues<float> back;
    back.reset(s);
    ASSERT_TRUE(back.assign_dense(dense));
    EXPECT_EQ(back.dense(), dense);
    EXPECT_EQ(back.at(3, 1, 2), 0.75f);

    std::vector<float> ghost = dense;
    ghost[std::size_t(s.index(-1, 0, 0))] = 1.0f;  // a ghost cell of face x-
    EXPECT_FALSE(back.assign_dense(ghost));
    EXPECT_EQ(back.entries(), 0u);  // nothing half-loaded

    // The plain path has no such field at all: its dense view is empty.
    const lbm::RowValues<float> none;
    EXPECT_TRUE(none.dense().empty());
}

// The density's use: set overwrites or inserts in x order; assign_where keeps exactly the cells
// it names, zero values included, and nothing else, whatever the other cells hold.
TEST(RowValues, SetsAndKeepsTheNamedCells) {
    const GridShape s = shape();
    lbm::RowValues<double> rho;
    rho.reset(s);
    rho.set(3, 2, 1, 1.25);
    rho.set(1, 2, 1, 0.5);
    rho.set(3, 2, 1, 0.75);  // overwritten, not added
    ASSERT_EQ(rho.row(2, 1).size(), 2u);
    EXPECT_EQ(rho.row(2, 1)[0].x, 1);
    EXPECT_EQ(rho.at(3, 2, 1), 0.75);
    EXPECT_EQ(rho.at(1, 2, 1), 0.5);
    EXPECT_EQ(rho.at(2, 2, 1), 0.0);

    std::vector<double> dense(std::size_t(s.storage_cells()), 9.0);  // stale values everywhere
    dense[std::size_t(s.index(4, 0, 2))] = 1.5;
    dense[std::size_t(s.index(0, 3, 0))] = 0.0;
    const auto named = [&](std::int64_t cell) {
        return cell == s.index(4, 0, 2) || cell == s.index(0, 3, 0);
    };
    rho.assign_where(dense, named);
    EXPECT_EQ(rho.entries(), 2u);
    EXPECT_EQ(rho.at(4, 0, 2), 1.5);
    EXPECT_EQ(rho.row(3, 0).size(), 1u);  // held, at 0
    EXPECT_EQ(rho.at(3, 2, 1), 0.0);      // the earlier entries are gone
    const std::vector<double> back = rho.dense();
    for (std::int64_t cell = 0; cell < s.storage_cells(); ++cell)
        EXPECT_EQ(back[std::size_t(cell)], named(cell) ? dense[std::size_t(cell)] : 0.0) << cell;
}

TEST(CompactRow, KeepsOrderThroughInsertsAndErasesAndCopies) {
    lbm::CompactRow<int> row;
    EXPECT_EQ(row.heap_bytes(), 0u);  // an empty row holds no block
    EXPECT_EQ(row.erase(row.begin(), row.end()), row.begin());
    for (int v = 0; v < 10; ++v) row.push_back(2 * v);  // grows past its first 4
    row.insert(row.begin() + 3, 5);
    ASSERT_EQ(row.size(), 11u);
    const std::vector<int> expected = {0, 2, 4, 5, 6, 8, 10, 12, 14, 16, 18};
    EXPECT_EQ(std::vector<int>(row.begin(), row.end()), expected);
    lbm::CompactRow<int> copy = row;
    row.erase(row.begin() + 1, row.begin() + 4);  // 2, 4, 5
    EXPECT_EQ(std::vector<int>(row.begin(), row.end()),
              (std::vector<int>{0, 6, 8, 10, 12, 14, 16, 18}));
    EXPECT_EQ(std::vector<int>(copy.begin(), copy.end()), expected);  // its own block
    EXPECT_GE(row.heap_bytes(), 11 * sizeof(int));
    row.clear();
    EXPECT_TRUE(row.empty());
    lbm::CompactRow<int> moved = std::move(copy);
    EXPECT_EQ(moved.size(), 11u);
    EXPECT_EQ(copy.heap_bytes(), 0u);
}

TEST(NextFlags, OpenRowsHoldTheirOwnBytesAndTheOthersReadTheFlags) {
    const GridShape s = shape();
    std::vector<std::uint8_t> flags(std::size_t(s.storage_cells()), 4);
    for (int z = -1; z <= s.nz; ++z)
        for (int y = -1; y <= s.ny; ++y) {
            flags[std::size_t(s.index(-1, y, z))] = 8;  // walls at both x ends
            flags[std::size_t(s.index(s.nx, y, z))] = 8;
        }
    std::vector<std::uint8_t> active(std::size_t(s.ny * s.nz), 0);
    active[1 + std::size_t(s.ny) * 2] = 1;  // row (1, 2)
    lbm::NextFlags next;
    EXPECT_FALSE(next.is_open());
    next.open(s, active, flags);
    EXPECT_TRUE(next.is_open());
    std::uint8_t* open_row = next.row(1, 2);
    for (int x = 0; x < s.nx; ++x) open_row[x] = std::uint8_t(x);
    // The open row reads its own bytes, its ghost ends the walls'; the flags are untouched.
    EXPECT_EQ(next.storage_row(1, 2)[1 + 3], 3);
    EXPECT_EQ(next.storage_row(1, 2)[0], 8);
    EXPECT_EQ(next.storage_row(1, 2)[s.nx + 1], 8);
    EXPECT_EQ(flags[std::size_t(s.index(3, 1, 2))], 4);
    // Every other row, ghost rows included, reads the flags.
    EXPECT_EQ(next.storage_row(2, 2), flags.data() + s.index(-1, 2, 2));
    EXPECT_EQ(next.storage_row(-1, -1), flags.data() + s.index(-1, -1, -1));
    EXPECT_EQ(next.storage_row(s.ny, s.nz), flags.data() + s.index(-1, s.ny, s.nz));
    EXPECT_EQ(next.bytes(),
              std::size_t(s.sy() * s.sz()) * sizeof(std::uint8_t*) + std::size_t(s.sx()));
    next.close();
    EXPECT_FALSE(next.is_open());
}

}  // namespace
}  // namespace lbmtrace
