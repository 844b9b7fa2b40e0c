// The free surface's sparse per-row fields (lbm::RowValues: the excess mass and the interface
// cells' density): what the dense fields they replaced did, cell by cell, and their dense views
// for checkpoints.
#include <cmath>
#include <cstdio>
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

}  // namespace
}  // namespace lbmtrace
