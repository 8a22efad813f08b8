#include <volren/core/ray.h>

#include <cmath>

#include <gtest/gtest.h>

namespace volren {
namespace {

const glm::dvec3 lo(0.0), hi(2.0, 3.0, 4.0);

TEST(IntersectBox, ObliqueRayThroughTheBox) {
    const Ray ray{{-1.0, 1.0, 1.0}, glm::normalize(glm::dvec3(1.0, 0.5, 0.0))};
    const auto hit = intersect_box(ray, lo, hi);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->t_enter, std::sqrt(1.25), 1e-12);
    EXPECT_NEAR(hit->t_exit, 3.0 * std::sqrt(1.25), 1e-12);
}

TEST(IntersectBox, AxisParallelRayInsideTheSlabs) {
    const Ray ray{{1.0, 1.5, -10.0}, {0.0, 0.0, 1.0}};
    const auto hit = intersect_box(ray, lo, hi);
    ASSERT_TRUE(hit);
    EXPECT_DOUBLE_EQ(hit->t_enter, 10.0);
    EXPECT_DOUBLE_EQ(hit->t_exit, 14.0);
}

TEST(IntersectBox, AxisParallelRayOnAFaceIsInside) {
    // Exactly on the x = 0 face: the closed box includes it, and no 0 * inf NaN appears.
    const Ray ray{{0.0, 1.0, -1.0}, {0.0, 0.0, 1.0}};
    const auto hit = intersect_box(ray, lo, hi);
    ASSERT_TRUE(hit);
    EXPECT_DOUBLE_EQ(hit->t_exit - hit->t_enter, 4.0);
}

TEST(IntersectBox, AxisParallelRayOutsideASlabMisses) {
    EXPECT_FALSE(intersect_box(Ray{{-1e-12, 1.0, -1.0}, {0.0, 0.0, 1.0}}, lo, hi));
    EXPECT_FALSE(intersect_box(Ray{{1.0, 3.0 + 1e-9, -1.0}, {0.0, 0.0, 1.0}}, lo, hi));
}

TEST(IntersectBox, GrazingAnEdgeGivesAZeroLengthChord) {
    // Through the edge x = 2, y = 0 at 45 degrees in the xy plane.
    const Ray ray{{1.0, -1.0, 2.0}, glm::normalize(glm::dvec3(1.0, 1.0, 0.0))};
    const auto hit = intersect_box(ray, lo, hi);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->t_exit - hit->t_enter, 0.0, 1e-12);
}

TEST(IntersectBox, ThroughACorner) {
    const Ray ray{{-1.0, -1.0, -1.0}, glm::normalize(glm::dvec3(1.0, 1.0, 1.0))};
    const auto hit = intersect_box(ray, lo, glm::dvec3(2.0));
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->t_enter, std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(hit->t_exit, 3.0 * std::sqrt(3.0), 1e-12);
}

TEST(IntersectBox, OriginInsideStartsAtZero) {
    const Ray ray{{1.0, 1.0, 1.0}, {0.0, -1.0, 0.0}};
    const auto hit = intersect_box(ray, lo, hi);
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->t_enter, 0.0);
    EXPECT_DOUBLE_EQ(hit->t_exit, 1.0);
}

TEST(IntersectBox, BoxBehindTheRayMisses) {
    EXPECT_FALSE(intersect_box(Ray{{1.0, 1.0, 10.0}, {0.0, 0.0, 1.0}}, lo, hi));
}

TEST(IntersectBox, FlatBoxIsHitWithZeroLength) {
    const auto hit = intersect_box(Ray{{0.5, 0.5, -1.0}, {0.0, 0.0, 1.0}}, lo, glm::dvec3(1.0, 1.0, 0.0));
    ASSERT_TRUE(hit);
    EXPECT_DOUBLE_EQ(hit->t_enter, 1.0);
    EXPECT_DOUBLE_EQ(hit->t_exit, 1.0);
}

TEST(IntersectBox, FarFromOriginStaysAccurate) {
    const glm::dvec3 offset(1e6);
    const Ray ray{offset + glm::dvec3(1.0, 1.5, -3.0), {0.0, 0.0, 1.0}};
    const auto hit = intersect_box(ray, offset + lo, offset + hi);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->t_exit - hit->t_enter, 4.0, 1e-9);
}

}  // namespace
}  // namespace volren
