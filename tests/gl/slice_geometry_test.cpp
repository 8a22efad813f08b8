#include "gl/slice_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <gtest/gtest.h>

namespace volren::gl {
namespace {

struct Box {
    glm::dvec3 min;
    glm::dvec3 max;
    glm::dvec3 center() const { return 0.5 * (min + max); }
    glm::dvec3 half() const { return 0.5 * (max - min); }
    double diagonal() const { return glm::length(max - min); }
    glm::dvec3 corner(int i) const {
        return {(i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z};
    }
};

// The extent [lowest, highest] of dot(direction, x) over the box, from its corners.
std::pair<double, double> extent_along(const Box& box, const glm::dvec3& direction) {
    double lowest = std::numeric_limits<double>::infinity();
    double highest = -lowest;
    for (int i = 0; i < 8; ++i) {
        lowest = std::min(lowest, glm::dot(direction, box.corner(i)));
        highest = std::max(highest, glm::dot(direction, box.corner(i)));
    }
    return {lowest, highest};
}

double cross_2d(const glm::dvec2& a, const glm::dvec2& b) {
    return a.x * b.y - a.y * b.x;
}

// Signed polygon area in the plane, positive for counter-clockwise seen from +n.
double signed_area(const std::vector<glm::dvec3>& polygon, const glm::dvec3& n) {
    glm::dvec3 twice_area(0.0);
    const glm::dvec3 origin = polygon.front();
    for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
        twice_area += glm::cross(polygon[i] - origin, polygon[i + 1] - origin);
    }
    return 0.5 * glm::dot(twice_area, glm::normalize(n));
}

// True when `polygon` is a cyclic rotation of `expected`, each vertex within `tolerance`.
bool same_cycle(const std::vector<glm::dvec3>& polygon, const std::vector<glm::dvec3>& expected, double tolerance) {
    if (polygon.size() != expected.size()) return false;
    for (std::size_t shift = 0; shift < expected.size(); ++shift) {
        bool all = true;
        for (std::size_t i = 0; i < expected.size() && all; ++i) {
            all = glm::length(polygon[i] - expected[(i + shift) % expected.size()]) <= tolerance;
        }
        if (all) return true;
    }
    return false;
}

std::string describe(const std::vector<glm::dvec3>& polygon) {
    std::ostringstream out;
    out.precision(17);
    out << polygon.size() << " vertices:";
    for (const glm::dvec3& p : polygon)
        out << " (" << p.x << ", " << p.y << ", " << p.z << ")";
    return out.str();
}

// ---------------------------------------------------------------------------------------------------------------
// Random planes against brute force

struct PlaneCheck {
    std::string failure;  ///< empty when every property holds
    bool area_checked = false;
    std::size_t vertex_count = 0;
};

// Checks every documented property of slice_polygon(box, normal, offset) and compares it with a brute-force
// sampling of the plane. `grid_angle` rotates the sampling grid so polygon edges do not line up with it.
PlaneCheck check_plane(const Box& box, const glm::dvec3& normal, double offset, double grid_angle) {
    PlaneCheck result;
    const std::vector<glm::dvec3> polygon = slice_polygon(box.min, box.max, normal, offset);
    result.vertex_count = polygon.size();
    const glm::dvec3 n = glm::normalize(normal);
    const double distance = offset / glm::length(normal);  // plane: dot(n, x) = distance
    const double diagonal = box.diagonal();
    const glm::dvec3 center = box.center();
    const glm::dvec3 half = box.half();
    // Vertex tolerances: the implementation merges at 1e-9 of the diagonal; rounding of 1e6 coordinates is ~1e-10.
    const double vertex_tolerance = 1e-8 * diagonal;
    std::ostringstream fail;

    // Vertex count, or emptiness only where the plane misses or grazes the box.
    const auto [lowest, highest] = extent_along(box, n);
    if (polygon.empty()) {
        if (distance > lowest + 1e-6 * diagonal && distance < highest - 1e-6 * diagonal) {
            fail << "empty, but the plane cuts the box (extent " << lowest << " .. " << highest << ")";
        }
    } else if (polygon.size() < 3 || polygon.size() > 6) {
        fail << "vertex count out of 3..6: " << describe(polygon);
    }

    // Every vertex on the plane and on the box surface; no two vertices alike.
    for (std::size_t i = 0; i < polygon.size(); ++i) {
        const glm::dvec3 local = polygon[i] - center;
        if (std::abs(glm::dot(n, polygon[i]) - distance) > vertex_tolerance) fail << "vertex " << i << " off plane; ";
        double nearest_face = std::numeric_limits<double>::infinity();
        for (int axis = 0; axis < 3; ++axis) {
            if (std::abs(local[axis]) > half[axis] + vertex_tolerance) fail << "vertex " << i << " outside box; ";
            nearest_face = std::min(nearest_face, std::abs(half[axis] - std::abs(local[axis])));
        }
        if (nearest_face > vertex_tolerance) fail << "vertex " << i << " not on a face; ";
        for (std::size_t j = i + 1; j < polygon.size(); ++j) {
            if (glm::length(polygon[i] - polygon[j]) <= 1e-9 * diagonal) {
                fail << "vertices " << i << ", " << j << " coincide; ";
            }
        }
    }

    // The test's own plane basis (u, v), cross(u, v) = n, rotated by grid_angle; the origin is the box centre
    // projected onto the plane.
    const glm::dvec3 helper = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 u0 = glm::normalize(glm::cross(helper, n));
    const glm::dvec3 v0 = glm::cross(n, u0);
    const glm::dvec3 u = std::cos(grid_angle) * u0 + std::sin(grid_angle) * v0;
    const glm::dvec3 v = glm::cross(n, u);
    const glm::dvec3 origin_local = (distance - glm::dot(n, center)) * n;  // relative to the box centre
    std::vector<glm::dvec2> planar;
    for (const glm::dvec3& p : polygon) {
        const glm::dvec3 r = p - center - origin_local;
        planar.emplace_back(glm::dot(r, u), glm::dot(r, v));
    }

    // Strictly convex and counter-clockwise seen from +n: every turn left, turning angles summing to one turn
    // (a pentagram also turns left at every vertex, but twice around).
    double turning = 0.0;
    for (std::size_t i = 0; i < planar.size(); ++i) {
        const glm::dvec2 a = planar[i];
        const glm::dvec2 b = planar[(i + 1) % planar.size()];
        const glm::dvec2 c = planar[(i + 2) % planar.size()];
        const double turn = cross_2d(b - a, c - b);
        if (!(turn > 0.0)) fail << "not convex counter-clockwise at vertex " << (i + 1) % planar.size() << "; ";
        turning += std::atan2(turn, glm::dot(b - a, c - b));
    }
    if (!planar.empty() && std::abs(turning - 2.0 * std::numbers::pi) > 1e-6) fail << "winds " << turning << "; ";

    // Brute force over a grid of cell centres on a square of side 2R around the origin, R = half the diagonal,
    // which covers the box's projection. Points within `margin` of the box surface or a polygon edge are
    // ambiguous and skipped: the grid is far coarser (diagonal / 200) than the margin, so few are.
    constexpr int kGrid = 200;
    const double radius = 0.5 * diagonal;
    const double cell = 2.0 * radius / kGrid;
    const double margin = 1e-7 * diagonal;
    std::vector<double> edge_length(planar.size());
    for (std::size_t i = 0; i < planar.size(); ++i) {
        edge_length[i] = glm::length(planar[(i + 1) % planar.size()] - planar[i]);
    }
    int inside_box_count = 0;
    int coverage_failures = 0;
    for (int row = 0; row < kGrid; ++row) {
        for (int column = 0; column < kGrid; ++column) {
            const glm::dvec2 q(-radius + (column + 0.5) * cell, -radius + (row + 0.5) * cell);
            const glm::dvec3 local = origin_local + q.x * u + q.y * v;
            double box_depth = std::numeric_limits<double>::infinity();  // > 0 inside the box
            for (int axis = 0; axis < 3; ++axis)
                box_depth = std::min(box_depth, half[axis] - std::abs(local[axis]));
            double polygon_depth =
                planar.empty() ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < planar.size(); ++i) {
                const glm::dvec2 edge = planar[(i + 1) % planar.size()] - planar[i];
                polygon_depth = std::min(polygon_depth, cross_2d(edge, q - planar[i]) / edge_length[i]);
            }
            if (box_depth > 0.0) ++inside_box_count;
            if (box_depth > margin && polygon_depth < -margin) ++coverage_failures;  // in the box, not the polygon
            if (polygon_depth > margin && box_depth < -margin) ++coverage_failures;  // in the polygon, not the box
        }
    }
    if (coverage_failures > 0) fail << coverage_failures << " grid points disagree on box vs polygon; ";

    // Area against the brute-force fraction of the square. The midpoint-sampled area of a shape spanning m cells
    // has an error of order sqrt(boundary cells), so 2% is only meaningful for shapes of 2000 cells and up.
    if (inside_box_count >= 2000) {
        result.area_checked = true;
        const double sampled_area = inside_box_count * cell * cell;
        const double area = polygon.empty() ? 0.0 : signed_area(polygon, n);
        if (std::abs(area - sampled_area) > 0.02 * sampled_area) {
            fail << "area " << area << " vs brute force " << sampled_area << "; ";
        }
    }

    result.failure = fail.str();
    if (!result.failure.empty()) result.failure += " polygon " + describe(polygon);
    return result;
}

glm::dvec3 random_normal(std::mt19937& rng) {
    std::uniform_int_distribution<int> kind(0, 3);
    std::uniform_int_distribution<int> axis(0, 2);
    std::uniform_int_distribution<int> coin(0, 1);
    const auto sign = [&] { return coin(rng) ? 1.0 : -1.0; };
    glm::dvec3 n(0.0);
    switch (kind(rng)) {
    case 0:  // axis-aligned: planes parallel to faces
        n[axis(rng)] = sign();
        break;
    case 1: {  // 45 degrees between two axes: planes containing an axis direction
        const int a = axis(rng);
        n[a] = sign();
        n[(a + 1 + coin(rng)) % 3] = sign();
        break;
    }
    case 2:  // along a space diagonal
        n = {sign(), sign(), sign()};
        break;
    default: {
        std::normal_distribution<double> gaussian;
        do {
            n = {gaussian(rng), gaussian(rng), gaussian(rng)};
        } while (glm::length(n) < 1e-3);
    }
    }
    return glm::normalize(n);
}

TEST(SlicePolygon, RandomPlanesMatchBruteForce) {
    std::mt19937 rng(20240611);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uniform_real_distribution<double> far(-1e6, 1e6);
    constexpr int kPlanes = 1000;
    int failures = 0;
    int areas_checked = 0;
    std::array<int, 7> by_vertex_count{};
    std::string first_failures;
    for (int plane = 0; plane < kPlanes; ++plane) {
        // A non-cube box, half of them about 1e6 from the origin.
        const glm::dvec3 corner =
            plane % 2 ? glm::dvec3(far(rng), far(rng), far(rng)) : glm::dvec3(unit(rng), unit(rng), unit(rng)) - 0.5;
        const glm::dvec3 size(1.0 + 3.0 * unit(rng), 1.0 + 3.0 * unit(rng), 1.0 + 3.0 * unit(rng));
        const Box box{corner, corner + size};

        // A unit normal, scaled to a non-unit length for a third of the planes.
        const glm::dvec3 n = random_normal(rng);
        const double scale = plane % 3 == 0 ? 0.1 + 10.0 * unit(rng) : 1.0;
        const auto [lowest, highest] = extent_along(box, n);
        double distance = lowest + (highest - lowest) * (-0.1 + 1.2 * unit(rng));  // a few miss
        if (unit(rng) < 0.2) distance = glm::dot(n, box.corner(static_cast<int>(8 * unit(rng)) % 8));
        const PlaneCheck check = check_plane(box, scale * n, scale * distance, 2.0 * std::numbers::pi * unit(rng));

        ++by_vertex_count[std::min<std::size_t>(check.vertex_count, 6)];
        areas_checked += check.area_checked ? 1 : 0;
        if (!check.failure.empty()) {
            if (++failures <= 5) first_failures += "plane " + std::to_string(plane) + ": " + check.failure + "\n";
        }
    }
    EXPECT_EQ(failures, 0) << first_failures;
    // The sample must exercise every shape and mostly be large enough for the area comparison.
    for (int count = 3; count <= 6; ++count)
        EXPECT_GT(by_vertex_count[count], 10) << count << "-gons";
    EXPECT_GT(by_vertex_count[0], 10) << "empty results";
    EXPECT_GT(areas_checked, kPlanes / 2);
}

// ---------------------------------------------------------------------------------------------------------------
// Specific cases

TEST(SlicePolygon, AxisAlignedMidPlaneIsTheCrossSection) {
    const glm::dvec3 lo(1.0, 2.0, 3.0), hi(4.0, 6.0, 8.0);
    const std::vector<glm::dvec3> expected = {{1, 2, 5.5}, {4, 2, 5.5}, {4, 6, 5.5}, {1, 6, 5.5}};
    const auto up = slice_polygon(lo, hi, {0, 0, 1}, 5.5);
    EXPECT_TRUE(same_cycle(up, expected, 1e-12)) << describe(up);
    // Seen from -z the same rectangle runs the other way; a non-unit normal scales the offset with it.
    const std::vector<glm::dvec3> reversed(expected.rbegin(), expected.rend());
    const auto down = slice_polygon(lo, hi, {0, 0, -10}, -55.0);
    EXPECT_TRUE(same_cycle(down, reversed, 1e-12)) << describe(down);
}

TEST(SlicePolygon, PlaneOnAFaceIsTheFaceRectangle) {
    const glm::dvec3 lo(1.0, 2.0, 3.0), hi(4.0, 6.0, 8.0);
    const auto top = slice_polygon(lo, hi, {0, 0, 1}, 8.0);
    EXPECT_TRUE(same_cycle(top, {{1, 2, 8}, {4, 2, 8}, {4, 6, 8}, {1, 6, 8}}, 0.0)) << describe(top);
    const auto left = slice_polygon(lo, hi, {1, 0, 0}, 1.0);
    EXPECT_TRUE(same_cycle(left, {{1, 2, 3}, {1, 6, 3}, {1, 6, 8}, {1, 2, 8}}, 0.0)) << describe(left);
}

TEST(SlicePolygon, PlaneThroughThreeCornersIsATriangle) {
    const auto triangle = slice_polygon(glm::dvec3(0.0), glm::dvec3(1.0), {1, 1, 1}, 1.0);
    EXPECT_TRUE(same_cycle(triangle, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, 1e-15)) << describe(triangle);
}

TEST(SlicePolygon, PlaneThroughOneCornerHasNoDuplicateVertices) {
    // x + 2y + 3z = 1 passes through the corner (1, 0, 0), where three edges meet.
    const auto triangle = slice_polygon(glm::dvec3(0.0), glm::dvec3(1.0), {1, 2, 3}, 1.0);
    EXPECT_TRUE(same_cycle(triangle, {{1, 0, 0}, {0, 0.5, 0}, {0, 0, 1.0 / 3.0}}, 1e-15)) << describe(triangle);
}

TEST(SlicePolygon, MidPlaneAlongTheSpaceDiagonalIsARegularHexagon) {
    const auto hexagon = slice_polygon(glm::dvec3(0.0), glm::dvec3(1.0), {1, 1, 1}, 1.5);
    const std::vector<glm::dvec3> expected = {{1, 0.5, 0}, {0.5, 1, 0}, {0, 1, 0.5},
                                              {0, 0.5, 1}, {0.5, 0, 1}, {1, 0, 0.5}};
    ASSERT_TRUE(same_cycle(hexagon, expected, 1e-15)) << describe(hexagon);
    // Regular hexagon of side sqrt(2)/2: area (3 sqrt(3) / 2) * side^2.
    EXPECT_NEAR(signed_area(hexagon, {1, 1, 1}), 3.0 * std::sqrt(3.0) / 4.0, 1e-14);
}

TEST(SlicePolygon, PlaneThroughTwoOppositeEdgesIsTheDiagonalRectangle) {
    // Far from the origin, where dot(n, corner) - offset rounds to ~1e-10 rather than 0 at the four corners.
    const glm::dvec3 lo(1e6, -2e6, 3e6), hi = lo + glm::dvec3(1.0, 1.0, 2.0);
    const glm::dvec3 n = glm::normalize(glm::dvec3(1, -1, 0));
    const auto rectangle = slice_polygon(lo, hi, n, glm::dot(n, 0.5 * (lo + hi)));
    ASSERT_EQ(rectangle.size(), 4u) << describe(rectangle);
    EXPECT_NEAR(signed_area(rectangle, n), std::sqrt(2.0) * 2.0, 1e-6);
}

TEST(SlicePolygon, PlaneTouchingOnlyAnEdgeOrACornerIsEmpty) {
    const glm::dvec3 lo(0.0), hi(1.0);
    EXPECT_TRUE(slice_polygon(lo, hi, {1, 1, 0}, 2.0).empty());   // the edge x = y = 1
    EXPECT_TRUE(slice_polygon(lo, hi, {1, 1, 0}, 0.0).empty());   // the edge x = y = 0
    EXPECT_TRUE(slice_polygon(lo, hi, {1, 1, 1}, 3.0).empty());   // the corner (1, 1, 1)
    EXPECT_TRUE(slice_polygon(lo, hi, {-1, 2, 1}, 3.0).empty());  // the corner (0, 1, 1)
}

TEST(SlicePolygon, PlaneMissingTheBoxIsEmpty) {
    const glm::dvec3 lo(0.0), hi(1.0);
    EXPECT_TRUE(slice_polygon(lo, hi, {0, 0, 1}, 1.0001).empty());
    EXPECT_TRUE(slice_polygon(lo, hi, {0, 0, 1}, -0.0001).empty());
    EXPECT_TRUE(slice_polygon(lo, hi, {1, 1, 1}, 5.0).empty());
    EXPECT_TRUE(slice_polygon(lo, hi, {1, 1, 1}, -1e-6).empty());
}

TEST(SlicePolygon, FlatBoxIsItsRectangleOnlyWhenThePlaneContainsIt) {
    const glm::dvec3 lo(0.0, 0.0, 2.0), hi(3.0, 4.0, 2.0);
    const std::vector<glm::dvec3> rectangle = {{0, 0, 2}, {3, 0, 2}, {3, 4, 2}, {0, 4, 2}};
    const auto up = slice_polygon(lo, hi, {0, 0, 1}, 2.0);
    EXPECT_TRUE(same_cycle(up, rectangle, 0.0)) << describe(up);
    const auto down = slice_polygon(lo, hi, {0, 0, -1}, -2.0);
    EXPECT_TRUE(same_cycle(down, {rectangle.rbegin(), rectangle.rend()}, 0.0)) << describe(down);
    // Any other plane meets the rectangle in a segment at most.
    EXPECT_TRUE(slice_polygon(lo, hi, {1, 0, 0}, 1.5).empty());
    EXPECT_TRUE(slice_polygon(lo, hi, {1, 1, 1}, 5.0).empty());
    EXPECT_TRUE(slice_polygon(lo, hi, {0, 0, 1}, 2.001).empty());
    // Flat on two or three axes: a segment or a point.
    EXPECT_TRUE(slice_polygon({0, 0, 2}, {3, 0, 2}, {0, 0, 1}, 2.0).empty());
    EXPECT_TRUE(slice_polygon({1, 1, 1}, {1, 1, 1}, {0, 0, 1}, 1.0).empty());
}

// ---------------------------------------------------------------------------------------------------------------
// slice_offsets

TEST(SliceOffsets, UnitCubeAlongZ) {
    const auto offsets = slice_offsets(glm::dvec3(0.0), glm::dvec3(1.0), {0, 0, 1}, 0.1, 0.05);
    ASSERT_EQ(offsets.size(), 10u);
    for (std::size_t i = 0; i < offsets.size(); ++i)
        EXPECT_NEAR(offsets[i], 0.95 - 0.1 * i, 1e-15);
}

TEST(SliceOffsets, PlanesOnTheBoundaryAreExcluded) {
    // k * 0.25 at 0 and 1 would only touch the faces.
    const auto along = slice_offsets(glm::dvec3(0.0), glm::dvec3(1.0), {0, 0, 1}, 0.25);
    EXPECT_EQ(along, (std::vector<double>{0.75, 0.5, 0.25}));
    // Looking along -z, offsets are -z: the farthest slice, z = 0.25, comes first.
    const auto against = slice_offsets(glm::dvec3(0.0), glm::dvec3(1.0), {0, 0, -1}, 0.25);
    EXPECT_EQ(against, (std::vector<double>{-0.25, -0.5, -0.75}));
}

TEST(SliceOffsets, PhaseShiftsThePlanesAndIsTakenModuloSpacing) {
    const glm::dvec3 lo(0.0), hi(1.0, 1.0, 5.0);
    const std::vector<double> expected = {4.3, 3.3, 2.3, 1.3, 0.3};
    for (const double phase : {0.3, 1.3, -0.7, 10.3}) {
        const auto offsets = slice_offsets(lo, hi, {0, 0, 1}, 1.0, phase);
        ASSERT_EQ(offsets.size(), expected.size()) << "phase " << phase;
        for (std::size_t i = 0; i < expected.size(); ++i)
            EXPECT_NEAR(offsets[i], expected[i], 1e-12);
    }
}

TEST(SliceOffsets, BackToFrontSpacedAndInsideForManyDirections) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uniform_real_distribution<double> far(-1e6, 1e6);
    for (int trial = 0; trial < 200; ++trial) {
        const glm::dvec3 corner = trial % 2 ? glm::dvec3(far(rng), far(rng), far(rng)) : glm::dvec3(-0.5);
        const Box box{corner, corner + glm::dvec3(1.0 + 3.0 * unit(rng), 1.0 + 3.0 * unit(rng), 1.0 + unit(rng))};
        const glm::dvec3 direction = random_normal(rng);
        const double spacing = 0.01 + unit(rng);
        const double phase = spacing * unit(rng);
        SCOPED_TRACE("trial " + std::to_string(trial));
        const auto offsets = slice_offsets(box.min, box.max, direction, spacing, phase);

        // Expected count by brute force over a generous range of k.
        const auto [lowest, highest] = extent_along(box, direction);
        std::size_t expected_count = 0;
        const auto k_begin = static_cast<std::int64_t>(std::floor((lowest - phase) / spacing)) - 3;
        const auto k_end = static_cast<std::int64_t>(std::ceil((highest - phase) / spacing)) + 3;
        for (std::int64_t k = k_begin; k <= k_end; ++k) {
            const double o = static_cast<double>(k) * spacing + phase;
            if (o > lowest && o < highest) ++expected_count;
        }
        EXPECT_EQ(offsets.size(), expected_count);

        const double rounding = 1e-12 * std::max(1.0, std::max(std::abs(lowest), std::abs(highest)));
        const glm::dvec3 camera = box.center() - 100.0 * box.diagonal() * direction;
        double previous_depth = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < offsets.size(); ++i) {
            EXPECT_GT(offsets[i], lowest);
            EXPECT_LT(offsets[i], highest);
            const double k = (offsets[i] - phase) / spacing;
            EXPECT_NEAR(k, std::round(k), 1e-6);
            if (i > 0) {
                EXPECT_NEAR(offsets[i - 1] - offsets[i], spacing, rounding);  // exact spacing, descending
            }
            // Back to front: each slice's polygon is nearer the camera than the previous one.
            const auto polygon = slice_polygon(box.min, box.max, direction, offsets[i]);
            ASSERT_GE(polygon.size(), 3u) << "offset " << offsets[i] << " strictly inside gives no polygon";
            glm::dvec3 centroid(0.0);
            for (const glm::dvec3& p : polygon)
                centroid += p - camera;
            const double depth = glm::dot(direction, centroid) / static_cast<double>(polygon.size());
            EXPECT_LT(depth, previous_depth);
            previous_depth = depth;
        }
    }
}

TEST(SliceOffsets, FlatAlongTheDirectionHasNoSlices) {
    EXPECT_TRUE(slice_offsets({0, 0, 2}, {3, 4, 2}, {0, 0, 1}, 0.1).empty());
    EXPECT_TRUE(slice_offsets({0, 0, 0}, {1, 1, 1}, {0, 0, 1}, 5.0, 2.0).empty());  // one gap wider than the box
}

TEST(SliceOffsets, RejectsNonPositiveSpacingAndAbsurdCounts) {
    const glm::dvec3 lo(0.0), hi(1.0), z(0, 0, 1);
    EXPECT_THROW(slice_offsets(lo, hi, z, 0.0), std::invalid_argument);
    EXPECT_THROW(slice_offsets(lo, hi, z, -0.1), std::invalid_argument);
    EXPECT_THROW(slice_offsets(lo, hi, z, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
    EXPECT_THROW(slice_offsets(lo, hi, z, std::numeric_limits<double>::infinity()), std::invalid_argument);
    EXPECT_THROW(slice_offsets(lo, hi, z, 0.1, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
    EXPECT_THROW(slice_offsets(lo, hi, z, 1e-7), std::invalid_argument);    // 1e7 slices
    EXPECT_THROW(slice_offsets(lo, hi, z, 1e-300), std::invalid_argument);  // would overflow any integer count
    EXPECT_THROW(slice_offsets(lo, hi, z, 0.999e-6), std::invalid_argument);
    // A box far beyond 2^52 spacings from the origin cannot tell neighbouring slices apart.
    EXPECT_THROW(slice_offsets(glm::dvec3(1e20), glm::dvec3(1e20 + 1e5), z, 1.0), std::invalid_argument);
    // 1e6 + 1 slices, k * spacing + phase for k = 0 .. 1e6, where spacing alone suggests just over 1e6.
    const double spacing = 1.0 / (1e6 + 0.5);
    EXPECT_THROW(slice_offsets(lo, hi, z, spacing, 0.1 * spacing), std::invalid_argument);
    // Exactly 1e6 slices is still allowed: (k + 0.5) * 1e-6 for k = 0 .. 999999.
    EXPECT_EQ(slice_offsets(lo, hi, z, 1e-6, 0.5e-6).size(), 1'000'000u);
}

}  // namespace
}  // namespace volren::gl
