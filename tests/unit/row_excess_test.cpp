// The free surface's sparse excess mass (lbm::RowExcess): what the dense field it replaced did,
// cell by cell, and its dense view for checkpoints.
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

TEST(RowExcess, AddsAsTheDenseFieldDidAndReadsZeroElsewhere) {
    lbm::RowExcess<float> excess;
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

TEST(RowExcess, DropsWhatThePredicateNamesAndEveryZero) {
    lbm::RowExcess<double> excess;
    excess.reset(shape());
    excess.add(1, 2, 0, 0.5);
    excess.add(3, 2, 0, 0.0);  // held, but 0: the same as none
    excess.add(5, 2, 0, 2.0);
    EXPECT_TRUE(excess.row_holds_any(2, 0));
    excess.drop_if(2, 0, [](int x, double) { return x == 1; });
    ASSERT_EQ(excess.row(2, 0).size(), 1u);
    EXPECT_EQ(excess.row(2, 0)[0].x, 5);
    EXPECT_EQ(excess.at(1, 2, 0), 0.0);
    excess.drop_if(2, 0, [](int, double amount) { return amount > 1; });
    EXPECT_FALSE(excess.row_holds_any(2, 0));
    EXPECT_EQ(excess.entries(), 0u);
}

TEST(RowExcess, DenseViewRoundTripsAndRefusesGhostCells) {
    const GridShape s = shape();
    lbm::RowExcess<float> excess;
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

    lbm::RowExcess<float> back;
    back.reset(s);
    ASSERT_TRUE(back.assign_dense(dense));
    EXPECT_EQ(back.dense(), dense);
    EXPECT_EQ(back.at(3, 1, 2), 0.75f);

    std::vector<float> ghost = dense;
    ghost[std::size_t(s.index(-1, 0, 0))] = 1.0f;  // a ghost cell of face x-
    EXPECT_FALSE(back.assign_dense(ghost));
    EXPECT_EQ(back.entries(), 0u);  // nothing half-loaded

    // The plain path has no excess field at all: its dense view is empty.
    const lbm::RowExcess<float> none;
    EXPECT_TRUE(none.dense().empty());
}

}  // namespace
}  // namespace lbmtrace
