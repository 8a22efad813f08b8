// Half-angle slicing's geometry (src/gl/half_angle.h): which way the slices face, their spacing, their order and the
// light buffer's projection. CPU only.

#include "gl/half_angle.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "gl/slice_geometry.h"

namespace volren::gl {
namespace {

const glm::dvec3 view = glm::normalize(glm::dvec3(0.2, 1.0, -0.3));

TEST(HalfAngle, LightFromTheViewersSideSlicesFrontToBackAlongTheBisector) {
    const glm::dvec3 to_light = glm::normalize(glm::dvec3(0.9, -1.0, 0.4));  // light travel within 90 degrees of view
    const HalfAngleSlicing slicing = half_angle_slicing(view, to_light, 0.5);
    EXPECT_TRUE(slicing.eye_front_to_back);
    // The bisector of the view and the light's travel: equal angles with both, and the same slab length along both.
    EXPECT_NEAR(glm::dot(slicing.normal, view), glm::dot(slicing.normal, -to_light), 1e-12);
    EXPECT_NEAR(glm::length(slicing.normal), 1.0, 1e-12);
    EXPECT_NEAR(slicing.spacing / glm::dot(slicing.normal, view), 0.5, 1e-12);
    EXPECT_NEAR(slicing.spacing / glm::dot(slicing.normal, -to_light), 0.5, 1e-12);
}

TEST(HalfAngle, LightFromBehindSlicesBackToFrontAlongTheInvertedViewsBisector) {
    const glm::dvec3 to_light = glm::normalize(glm::dvec3(0.5, 1.0, 0.2));  // the light shines towards the viewer
    const HalfAngleSlicing slicing = half_angle_slicing(view, to_light, 0.5);
    EXPECT_FALSE(slicing.eye_front_to_back);
    EXPECT_NEAR(glm::dot(slicing.normal, -view), glm::dot(slicing.normal, -to_light), 1e-12);
    EXPECT_GT(glm::dot(slicing.normal, -to_light), 0.0) << "the normal points the way the light travels";
    EXPECT_NEAR(slicing.spacing / std::abs(glm::dot(slicing.normal, view)), 0.5, 1e-12);
}

TEST(HalfAngle, AHeadlightSlicesAlongTheView) {
    const HalfAngleSlicing slicing = half_angle_slicing(view, -view, 0.25);
    EXPECT_TRUE(slicing.eye_front_to_back);
    EXPECT_NEAR(glm::length(slicing.normal - view), 0.0, 1e-12);
    EXPECT_NEAR(slicing.spacing, 0.25, 1e-12);
}

TEST(HalfAngle, OffsetsRunAwayFromTheLight) {
    const glm::dvec3 lo(0.0), hi(10.0, 6.0, 4.0);
    const glm::dvec3 to_light = glm::normalize(glm::dvec3(0.3, -0.2, 1.0));
    const HalfAngleSlicing slicing = half_angle_slicing(view, to_light, 0.5);
    const std::vector<double> offsets = half_angle_offsets(lo, hi, slicing);
    ASSERT_GT(offsets.size(), 10u);
    // Plane dot(-normal, x) = offset: the first polygon is nearest the light, each next one further along its travel.
    auto along_the_light = [&](double offset) {
        const std::vector<glm::dvec3> polygon = slice_polygon(lo, hi, -slicing.normal, offset);
        glm::dvec3 centre(0.0);
        for (const glm::dvec3& p : polygon)
            centre += p / double(polygon.size());
        return glm::dot(slicing.normal, centre);
    };
    for (std::size_t n = 1; n < offsets.size(); ++n) {
        EXPECT_NEAR(offsets[n - 1] - offsets[n], slicing.spacing, 1e-9);
        EXPECT_LT(along_the_light(offsets[n - 1]), along_the_light(offsets[n]));
    }
}

TEST(HalfAngle, AnEyeInsideOrBesideTheBoxIsNotSorted) {
    const glm::dvec3 lo(0.0), hi(10.0);
    const HalfAngleSlicing slicing = half_angle_slicing(view, -view, 0.5);
    EXPECT_TRUE(slices_sorted_for_eye(lo, hi, slicing, glm::dvec3(5.0) - 40.0 * view));
    EXPECT_FALSE(slices_sorted_for_eye(lo, hi, slicing, glm::dvec3(5.0)));
    const HalfAngleSlicing behind = half_angle_slicing(view, view, 0.5);
    EXPECT_TRUE(slices_sorted_for_eye(lo, hi, behind, glm::dvec3(5.0) - 40.0 * view));
    EXPECT_FALSE(slices_sorted_for_eye(lo, hi, behind, glm::dvec3(5.0)));
}

TEST(HalfAngle, TheLightProjectionMapsTheBoundingSphereIntoClipSpace) {
    const glm::dvec3 to_light = glm::normalize(glm::dvec3(0.0, 0.0, 1.0));  // parallel to an axis: a valid up vector
    const double radius = 7.0;
    const glm::dmat4 projection = light_view_projection(to_light, radius);
    for (const glm::dvec3 p : {glm::dvec3(radius, 0, 0), glm::dvec3(0, radius, 0), glm::dvec3(0, 0, radius),
                               glm::dvec3(0, 0, -radius), glm::dvec3(-radius, 0, 0)}) {
        const glm::dvec4 clip = projection * glm::dvec4(p, 1.0);
        for (int c = 0; c < 3; ++c)
            EXPECT_LE(std::abs(clip[c]), 1.0 + 1e-9) << c;
        EXPECT_NEAR(clip.w, 1.0, 1e-12);
    }
    // Along the light the projection does not move a point's (x, y).
    const glm::dvec4 a = projection * glm::dvec4(1.0, 2.0, 3.0, 1.0), b = projection * glm::dvec4(1.0, 2.0, -3.0, 1.0);
    EXPECT_NEAR(a.x, b.x, 1e-12);
    EXPECT_NEAR(a.y, b.y, 1e-12);
}

TEST(HalfAngle, LightBufferSizeFollowsTheStride) {
    EXPECT_EQ(light_buffer_size(50.0, 1.0, 1, 4096), 100);
    EXPECT_EQ(light_buffer_size(50.0, 1.0, 2, 4096), 50);
    EXPECT_EQ(light_buffer_size(50.0, 1.0, 4, 4096), 25);
    EXPECT_EQ(light_buffer_size(50.0, 0.01, 1, 4096), 4096) << "capped at GL_MAX_TEXTURE_SIZE";
    EXPECT_EQ(light_buffer_size(1.0, 1.0, 4, 4096), 16) << "at least 16 texels";
}

}  // namespace
}  // namespace volren::gl
