#include "slice_geometry.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace volren::gl {
namespace {

constexpr double kRelativeTolerance = 1e-9;     // of the box diagonal: merge and "on the plane" distance
constexpr double kCoordinateTolerance = 1e-14;  // of the coordinates' magnitude: rounding of dot(n, x) - offset
constexpr std::int64_t kMaxSliceCount = 1'000'000;

// Corner i of the box takes box_max on axis a when bit a of i is set, box_min otherwise.
glm::dvec3 box_corner(const glm::dvec3& box_min, const glm::dvec3& box_max, int i) {
    return {(i & 1) ? box_max.x : box_min.x, (i & 2) ? box_max.y : box_min.y, (i & 4) ? box_max.z : box_min.z};
}

double max_abs_component(const glm::dvec3& v) {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

// A right-handed basis (u, v) of the plane with cross(u, v) = n, so that increasing angle atan2(v, u) turns
// counter-clockwise seen from the side n points to.
void plane_basis(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& v) {
    const glm::dvec3 a = glm::abs(n);
    const glm::dvec3 helper = (a.x <= a.y && a.x <= a.z) ? glm::dvec3(1, 0, 0)
                              : (a.y <= a.z)             ? glm::dvec3(0, 1, 0)
                                                         : glm::dvec3(0, 0, 1);
    u = glm::normalize(glm::cross(n, helper));
    v = glm::cross(n, u);
}

double cross_2d(const glm::dvec2& a, const glm::dvec2& b) {
    return a.x * b.y - a.y * b.x;
}

}  // namespace

std::vector<glm::dvec3> slice_polygon(const glm::dvec3& box_min, const glm::dvec3& box_max, const glm::dvec3& normal,
                                      double offset) {
    const double normal_length = glm::length(normal);
    assert(normal_length > 0.0 && "slice_polygon: normal must be non-zero");
    assert(box_min.x <= box_max.x && box_min.y <= box_max.y && box_min.z <= box_max.z);
    const double diagonal = glm::length(box_max - box_min);
    if (!(normal_length > 0.0) || !(diagonal > 0.0)) return {};

    // Work with the unit normal and signed distances measured from the box centre, which keeps the corner terms
    // exact-ish for a box far from the origin; only the plane's own offset carries the cancellation error.
    const glm::dvec3 n = normal / normal_length;
    const glm::dvec3 center = 0.5 * (box_min + box_max);
    const double plane_distance = offset / normal_length - glm::dot(n, center);
    const double tolerance = kRelativeTolerance * diagonal +
                             kCoordinateTolerance * (max_abs_component(center) + std::abs(offset / normal_length));

    // Signed distance of each corner from the plane; corners within the tolerance count as on it, so a plane
    // through a vertex yields that vertex once instead of three nearly equal edge crossings.
    std::array<double, 8> corner_distance{};
    for (int i = 0; i < 8; ++i) {
        const double s = glm::dot(n, box_corner(box_min, box_max, i) - center) - plane_distance;
        corner_distance[i] = std::abs(s) <= tolerance ? 0.0 : s;
    }

    std::vector<glm::dvec3> points;
    const auto add_point = [&](const glm::dvec3& p) {
        for (const glm::dvec3& q : points) {
            if (glm::length(p - q) <= tolerance) return;  // flat boxes repeat corners and crossings
        }
        points.push_back(p);
    };

    // Collect corners on the plane and the crossings of the 12 edges (corner pairs differing in one bit).
    for (int i = 0; i < 8; ++i) {
        if (corner_distance[i] == 0.0) add_point(box_corner(box_min, box_max, i));
    }
    for (int axis = 0; axis < 3; ++axis) {
        const int bit = 1 << axis;
        for (int a = 0; a < 8; ++a) {
            if (a & bit) continue;
            const int b = a | bit;
            const double sa = corner_distance[a];
            const double sb = corner_distance[b];
            if (!((sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0))) continue;
            // The crossing keeps the edge's two fixed coordinates exactly, so it lies on the faces it should.
            const double t = sa / (sa - sb);
            glm::dvec3 p = box_corner(box_min, box_max, a);
            p[axis] = std::clamp(box_min[axis] + t * (box_max[axis] - box_min[axis]), box_min[axis], box_max[axis]);
            add_point(p);
        }
    }
    if (points.size() < 3) return {};

    // Order by angle around the centroid in the plane's 2D basis: counter-clockwise looking along -normal.
    glm::dvec3 u, v;
    plane_basis(n, u, v);
    glm::dvec3 centroid(0.0);
    for (const glm::dvec3& p : points)
        centroid += p - center;
    centroid /= static_cast<double>(points.size());
    std::vector<std::pair<double, glm::dvec3>> by_angle;
    by_angle.reserve(points.size());
    for (const glm::dvec3& p : points) {
        const glm::dvec3 r = p - center - centroid;
        by_angle.emplace_back(std::atan2(glm::dot(r, v), glm::dot(r, u)), p);
    }
    std::sort(by_angle.begin(), by_angle.end(), [](const auto& x, const auto& y) { return x.first < y.first; });

    // Drop vertices within the tolerance of the line through their neighbours (a sliver the tolerance blurred),
    // so the result is strictly convex.
    std::vector<glm::dvec2> planar;
    points.clear();
    for (const auto& [angle, p] : by_angle) {
        points.push_back(p);
        planar.emplace_back(glm::dot(p - center, u), glm::dot(p - center, v));
    }
    for (bool removed = true; removed && points.size() >= 3;) {
        removed = false;
        for (std::size_t i = 0; i < points.size() && points.size() >= 3; ++i) {
            const std::size_t prev = (i + points.size() - 1) % points.size();
            const std::size_t next = (i + 1) % points.size();
            const glm::dvec2 chord = planar[next] - planar[prev];
            const double chord_length = glm::length(chord);
            const double height = std::abs(cross_2d(chord, planar[i] - planar[prev])) / chord_length;
            if (chord_length > tolerance && height > tolerance) continue;
            points.erase(points.begin() + static_cast<std::ptrdiff_t>(i));
            planar.erase(planar.begin() + static_cast<std::ptrdiff_t>(i));
            removed = true;
            break;
        }
    }
    if (points.size() < 3) return {};
    return points;
}

std::vector<double> slice_offsets(const glm::dvec3& box_min, const glm::dvec3& box_max,
                                  const glm::dvec3& view_direction, double spacing, double phase) {
    assert(std::abs(glm::length(view_direction) - 1.0) < 1e-6 && "slice_offsets: view_direction must be unit");
    if (!(spacing > 0.0) || !std::isfinite(spacing)) {
        throw std::invalid_argument("slice_offsets: spacing must be positive and finite, got " +
                                    std::to_string(spacing));
    }
    if (!std::isfinite(phase)) throw std::invalid_argument("slice_offsets: phase must be finite");
    phase = std::fmod(phase, spacing);
    if (phase < 0.0) phase += spacing;
    if (phase >= spacing) phase = 0.0;  // -tiny + spacing rounded up to spacing: the same planes

    // The box's extent [lowest, highest] along the direction: centre projection +- the half extents' support.
    const glm::dvec3 center = 0.5 * (box_min + box_max);
    const glm::dvec3 half = 0.5 * (box_max - box_min);
    const double radius = glm::dot(glm::abs(view_direction), half);
    const double lowest = glm::dot(view_direction, center) - radius;
    const double highest = glm::dot(view_direction, center) + radius;

    // An open interval of length L holds at least L/spacing - 1 slices: reject before any integer conversion.
    if ((highest - lowest) / spacing - 1.0 > static_cast<double>(kMaxSliceCount)) {
        throw std::invalid_argument("slice_offsets: spacing " + std::to_string(spacing) + " gives more than " +
                                    std::to_string(kMaxSliceCount) + " slices");
    }
    constexpr double kMaxExactIndex = 4503599627370496.0;  // 2^52: k * spacing + phase still tells k from k+1
    if (std::max(std::abs(lowest), std::abs(highest)) / spacing > kMaxExactIndex) {
        throw std::invalid_argument("slice_offsets: box offsets too large relative to spacing " +
                                    std::to_string(spacing));
    }

    // Integer range of k with lowest < k*spacing + phase < highest; the floor/ceil guesses are corrected against
    // the very expression that produces the offsets, so rounding cannot put a slice on or outside the extent.
    const auto offset_of = [&](std::int64_t k) { return static_cast<double>(k) * spacing + phase; };
    auto k_first = static_cast<std::int64_t>(std::floor((lowest - phase) / spacing)) + 1;
    while (offset_of(k_first) <= lowest)
        ++k_first;
    while (offset_of(k_first - 1) > lowest)
        --k_first;
    auto k_last = static_cast<std::int64_t>(std::ceil((highest - phase) / spacing)) - 1;
    while (offset_of(k_last) >= highest)
        --k_last;
    while (offset_of(k_last + 1) < highest)
        ++k_last;

    const std::int64_t count = k_last - k_first + 1;
    if (count <= 0) return {};
    if (count > kMaxSliceCount) {
        throw std::invalid_argument("slice_offsets: spacing " + std::to_string(spacing) + " gives " +
                                    std::to_string(count) + " slices, more than " + std::to_string(kMaxSliceCount));
    }

    // Back to front: a camera looking along view_direction sees larger offsets farther away.
    std::vector<double> offsets;
    offsets.reserve(static_cast<std::size_t>(count));
    for (std::int64_t k = k_last; k >= k_first; --k)
        offsets.push_back(offset_of(k));
    return offsets;
}

}  // namespace volren::gl
