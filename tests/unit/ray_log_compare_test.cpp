// compare_ray_logs (common/ray_log.h): where two logs of one sample agree and where they part.
#include <vector>

#include <gtest/gtest.h>

#include "common/ray_log.h"

namespace lbmtrace {
namespace {

RayEvent event(RayEventKind kind, int level = 1) {
    RayEvent e;
    e.kind = kind;
    e.level = level;
    return e;
}

RayEvent cell(int x, double t_in, double t_out) {
    RayEvent e = event(RayEventKind::dual_cell);
    e.cell = {x, 0, 0};
    e.t_in = t_in;
    e.t_out = t_out;
    return e;
}

/// camera ray, three dual cells, a root, a liquid hit, the sky beyond.
std::vector<RayEvent> path() {
    RayEvent root = event(RayEventKind::root);
    root.cell = {2, 0, 0};
    root.t = 2.5;
    root.detail = "crossing";
    RayEvent hit = event(RayEventKind::liquid_hit);
    hit.t = 2.5;
    return {event(RayEventKind::camera_ray), cell(0, 0, 1), cell(1, 1, 2), cell(2, 2, 3), root, hit,
            event(RayEventKind::sky, 2)};
}

TEST(RayLogCompare, EqualLogsAgreeAndCountTheirEvents) {
    const RayLogComparison c = compare_ray_logs(path(), path(), 1e-4);
    EXPECT_TRUE(c.agree);
    EXPECT_EQ(c.matched, path().size());
    EXPECT_EQ(c.skipped, 0u);
}

TEST(RayLogCompare, NamesTheFirstEventWhereACellOrAtDiffers) {
    std::vector<RayEvent> other = path();
    other[2].cell.x = 7;
    RayLogComparison c = compare_ray_logs(path(), other, 1e-4);
    EXPECT_FALSE(c.agree);
    EXPECT_EQ(c.first, 2u);
    EXPECT_EQ(c.second, 2u);
    EXPECT_NE(c.reason.find("dual cell"), std::string::npos) << c.reason;

    other = path();
    other[4].t += 2e-4;  // the root, beyond the tolerance
    c = compare_ray_logs(path(), other, 1e-4);
    EXPECT_FALSE(c.agree);
    EXPECT_EQ(c.first, 4u);
    other[4].t = path()[4].t + 5e-5;  // within it
    c = compare_ray_logs(path(), other, 1e-4);
    EXPECT_TRUE(c.agree) << c.reason;
    EXPECT_NEAR(c.max_t_difference, 5e-5, 1e-12);
}

TEST(RayLogCompare, AnotherKindOrLevelParts) {
    std::vector<RayEvent> other = path();
    other.back().kind = RayEventKind::floor_hit;
    RayLogComparison c = compare_ray_logs(path(), other, 1e-4);
    EXPECT_FALSE(c.agree);
    EXPECT_EQ(c.first, path().size() - 1);
    other = path();
    other.back().level = 3;
    c = compare_ray_logs(path(), other, 1e-4);
    EXPECT_FALSE(c.agree);
    EXPECT_NE(c.reason.find("level"), std::string::npos);
}

TEST(RayLogCompare, SkipsTrailingCellsWithoutARootAndNotes) {
    // One walk stops at the floor, the other walks two more empty cells: the same path.
    std::vector<RayEvent> a = {event(RayEventKind::camera_ray), cell(0, 0, 1), cell(1, 1, 2),
                               cell(2, 2, 3), event(RayEventKind::floor_hit)};
    std::vector<RayEvent> b = {event(RayEventKind::camera_ray), cell(0, 0, 1),
                               event(RayEventKind::note), event(RayEventKind::floor_hit)};
    const RayLogComparison c = compare_ray_logs(a, b, 1e-4);
    EXPECT_TRUE(c.agree) << c.reason;
    EXPECT_EQ(c.skipped, 2u);
    // Extra cells that end in a root are a real difference.
    std::vector<RayEvent> rooted = a;
    RayEvent root = event(RayEventKind::root);
    root.cell = {2, 0, 0};
    rooted.insert(rooted.end() - 1, root);
    EXPECT_FALSE(compare_ray_logs(rooted, b, 1e-4).agree);
}

TEST(RayLogCompare, AnExitOnTheFloorEqualsTheFloorHit) {
    // One side finds the liquid's exit on the floor and applies the contact rule; the other
    // meets the floor first.
    RayEvent root = event(RayEventKind::root);
    root.t = 4.0;
    RayEvent exit = event(RayEventKind::liquid_hit);
    exit.t = 4.0;
    exit.inside = true;
    RayEvent contact = event(RayEventKind::contact);
    contact.t = 4.0;
    contact.detail = "floor";
    RayEvent floor = event(RayEventKind::floor_hit);
    floor.t = 4.0;
    const std::vector<RayEvent> a = {
        event(RayEventKind::camera_ray), cell(0, 0, 4), root, exit, contact, floor};
    const std::vector<RayEvent> b = {event(RayEventKind::camera_ray), cell(0, 0, 4), floor};
    RayLogComparison c = compare_ray_logs(a, b, 1e-4);
    EXPECT_TRUE(c.agree) << c.reason;
    EXPECT_EQ(c.skipped, 3u);
    c = compare_ray_logs(b, a, 1e-4);
    EXPECT_TRUE(c.agree) << c.reason;
    // Not when the floor is elsewhere.
    std::vector<RayEvent> far = b;
    far.back().t = 5.0;
    EXPECT_FALSE(compare_ray_logs(a, far, 1e-4).agree);
}

}  // namespace
}  // namespace lbmtrace
