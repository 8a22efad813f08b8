#include <volren/core/transfer_function_2d.h>

#include <volren/core/transfer_function.h>

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace volren {
namespace {

IsovalueContours one_surface(double value, double alpha, double width, glm::dvec3 rgb = glm::dvec3(1.0)) {
    IsovalueSurface surface;
    surface.value = value;
    surface.alpha = alpha;
    surface.width = width;
    surface.rgb = rgb;
    return IsovalueContours{{surface}};
}

void expect_valid(const glm::dvec4& rgba) {
    for (int c = 0; c < 4; ++c) {
        EXPECT_TRUE(std::isfinite(rgba[c])) << c;
        EXPECT_GE(rgba[c], 0.0) << c;
        EXPECT_LE(rgba[c], 1.0) << c;
    }
}

// Levoy 1988, eq. 4.1.
TEST(IsovalueContours, FullOpacityAtTheIsovalue) {
    const TransferFunction2D tf = one_surface(100.0, 0.8, 2.0, {0.2, 0.4, 0.6});
    const glm::dvec4 rgba = evaluate(tf, 100.0, 5.0, 10.0);
    EXPECT_DOUBLE_EQ(rgba.a, 0.8);
    EXPECT_DOUBLE_EQ(rgba.r, 0.2);
    EXPECT_DOUBLE_EQ(rgba.g, 0.4);
    EXPECT_DOUBLE_EQ(rgba.b, 0.6);
}

TEST(IsovalueContours, HalfOpacityAtHalfTheThickness) {
    // r |grad f| = 2 * 5 = 10 value units: at distance 5 (r/2 in world units) half of a_v.
    const TransferFunction2D tf = one_surface(100.0, 0.8, 2.0);
    EXPECT_DOUBLE_EQ(evaluate(tf, 105.0, 5.0, 10.0).a, 0.4);
    EXPECT_DOUBLE_EQ(evaluate(tf, 95.0, 5.0, 10.0).a, 0.4);
    EXPECT_DOUBLE_EQ(evaluate(tf, 102.5, 5.0, 10.0).a, 0.6);
}

TEST(IsovalueContours, ZeroBeyondTheThickness) {
    const TransferFunction2D tf = one_surface(100.0, 0.8, 2.0);
    EXPECT_EQ(evaluate(tf, 110.0, 5.0, 10.0).a, 0.0);  // exactly at r |grad f|
    EXPECT_EQ(evaluate(tf, 110.5, 5.0, 10.0).a, 0.0);
    EXPECT_EQ(evaluate(tf, 80.0, 5.0, 10.0), glm::dvec4(0.0));  // colour 0 when nothing is opaque
    // A steeper gradient makes the same value distance a thinner slice of the surface: more opaque.
    EXPECT_GT(evaluate(tf, 110.5, 50.0, 100.0).a, 0.7);
}

TEST(IsovalueContours, ZeroGradientKeepsOnlyTheIsovalue) {
    const TransferFunction2D tf = one_surface(100.0, 0.8, 2.0);
    EXPECT_EQ(evaluate(tf, 100.0, 0.0, 10.0).a, 0.8);
    EXPECT_EQ(evaluate(tf, 100.0 + 1e-12, 0.0, 10.0).a, 0.0);
    EXPECT_EQ(evaluate(tf, 99.0, 0.0, 10.0).a, 0.0);
    // A gradient so small that r |grad f| underflows behaves like zero, without a 0/0.
    const glm::dvec4 tiny = evaluate(one_surface(0.0, 0.5, 1e-300), 0.0, 1e-300, 1.0);
    EXPECT_EQ(tiny.a, 0.5);
    expect_valid(tiny);
}

TEST(IsovalueContours, TwoSurfacesCombineByEquation42) {
    // Levoy 1988, eq. 4.2: alpha = 1 - (1 - a1)(1 - a2); colour the alpha-weighted mean.
    IsovalueContours contours = one_surface(100.0, 0.8, 2.0, {1.0, 0.0, 0.0});
    contours.surfaces.push_back(one_surface(104.0, 0.6, 1.0, {0.0, 0.0, 1.0}).surfaces[0]);
    // At f = 102, |grad f| = 4: surface 1 reach 8, distance 2 -> 0.8 * 0.75 = 0.6; surface 2 reach 4, distance 2
    // -> 0.6 * 0.5 = 0.3.
    const glm::dvec4 rgba = evaluate(contours, 102.0, 4.0, 10.0);
    EXPECT_NEAR(rgba.a, 1.0 - (1.0 - 0.6) * (1.0 - 0.3), 1e-15);
    EXPECT_NEAR(rgba.r, 0.6 / 0.9, 1e-15);
    EXPECT_NEAR(rgba.g, 0.0, 1e-15);
    EXPECT_NEAR(rgba.b, 0.3 / 0.9, 1e-15);
}

TEST(IsovalueContours, AlwaysFiniteAndInRange) {
    const double big = std::numeric_limits<double>::max();
    const double tiny = std::numeric_limits<double>::denorm_min();
    IsovalueContours contours = one_surface(-big, 1.0, 1e300);
    contours.surfaces.push_back(one_surface(big, 0.7, 1e-300).surfaces[0]);
    contours.surfaces.push_back(one_surface(0.0, 0.3, 1.0).surfaces[0]);
    const double values[] = {-big, -1e300, -1.0, -tiny, 0.0, tiny, 1.0, 1e300, big};
    const double gradients[] = {0.0, tiny, 1e-300, 1.0, 1e300, big};
    for (double v : values)
        for (double g : gradients) {
            SCOPED_TRACE(testing::Message() << "value " << v << " gradient " << g);
            expect_valid(evaluate(contours, v, g, big));
        }
    EXPECT_EQ(evaluate(contours, std::nan(""), 1.0, 1.0), glm::dvec4(0.0));
}

RegionBoundaries two_materials() {
    // Levoy 1988, eq. 4.3: soft tissue at 100 (alpha 0.2, red), bone at 300 (alpha 1, white).
    return RegionBoundaries{{{100.0, {1.0, 0.0, 0.0}, 0.2}, {300.0, {1.0, 1.0, 1.0}, 1.0}}};
}

TEST(RegionBoundaries, InterpolatesBetweenMaterials) {
    const TransferFunction2D tf = two_materials();
    // Gradient equal to the maximum: the normalised magnitude is 1.
    const glm::dvec4 quarter = evaluate(tf, 150.0, 20.0, 20.0);
    EXPECT_NEAR(quarter.a, 0.2 * 0.75 + 1.0 * 0.25, 1e-15);
    EXPECT_NEAR(quarter.r, 1.0, 1e-15);
    EXPECT_NEAR(quarter.g, 0.25, 1e-15);
    EXPECT_NEAR(evaluate(tf, 100.0, 20.0, 20.0).a, 0.2, 1e-15);
    EXPECT_NEAR(evaluate(tf, 300.0, 20.0, 20.0).a, 1.0, 1e-15);
}

TEST(RegionBoundaries, ScaledByTheNormalisedGradient) {
    const TransferFunction2D tf = two_materials();
    const double at_max = evaluate(tf, 200.0, 40.0, 40.0).a;
    EXPECT_NEAR(at_max, 0.6, 1e-15);
    EXPECT_NEAR(evaluate(tf, 200.0, 10.0, 40.0).a, 0.6 * 0.25, 1e-15);
    EXPECT_EQ(evaluate(tf, 200.0, 0.0, 40.0).a, 0.0);
    // Above the maximum the normalised magnitude is clamped to 1.
    EXPECT_NEAR(evaluate(tf, 200.0, 400.0, 40.0).a, 0.6, 1e-15);
    // No gradient anywhere in the volume (max <= 0): normalised magnitude 0, transparent.
    EXPECT_EQ(evaluate(tf, 200.0, 5.0, 0.0).a, 0.0);
    EXPECT_EQ(evaluate(tf, 200.0, 5.0, -1.0).a, 0.0);
}

TEST(RegionBoundaries, ZeroOutsideTheMaterials) {
    const TransferFunction2D tf = two_materials();
    EXPECT_EQ(evaluate(tf, 99.999, 40.0, 40.0), glm::dvec4(0.0));
    EXPECT_EQ(evaluate(tf, 300.001, 40.0, 40.0), glm::dvec4(0.0));
    EXPECT_EQ(evaluate(RegionBoundaries{}, 1.0, 1.0, 1.0), glm::dvec4(0.0));
    const double big = std::numeric_limits<double>::max();
    const TransferFunction2D wide = RegionBoundaries{{{-big, {0, 0, 0}, 0.0}, {big, {1, 1, 1}, 1.0}}};
    const glm::dvec4 middle = evaluate(wide, 0.0, 1.0, 1.0);
    expect_valid(middle);
    EXPECT_NEAR(middle.a, 0.5, 1e-15);
}

Widget2D widget(Widget2D::Shape shape, glm::dvec2 values, glm::dvec2 gradients, double alpha,
                glm::dvec3 rgb = glm::dvec3(1.0)) {
    Widget2D w;
    w.shape = shape;
    w.value_range = values;
    w.gradient_range = gradients;
    w.alpha = alpha;
    w.rgb = rgb;
    return w;
}

TEST(Widgets2D, RectangleInsideAndOutside) {
    const TransferFunction2D tf = Widgets2D{{widget(Widget2D::Shape::rectangle, {10, 20}, {1, 5}, 0.5)}};
    EXPECT_EQ(evaluate(tf, 15.0, 3.0, 10.0).a, 0.5);
    EXPECT_EQ(evaluate(tf, 10.0, 1.0, 10.0).a, 0.5);  // corners belong to it
    EXPECT_EQ(evaluate(tf, 20.0, 5.0, 10.0).a, 0.5);
    EXPECT_EQ(evaluate(tf, 9.99, 3.0, 10.0).a, 0.0);
    EXPECT_EQ(evaluate(tf, 15.0, 0.99, 10.0).a, 0.0);
    EXPECT_EQ(evaluate(tf, 15.0, 5.01, 10.0).a, 0.0);
}

TEST(Widgets2D, TriangleWidensWithTheGradient) {
    // Apex at (15, 0), base [10, 20] at gradient 10.
    const TransferFunction2D tf = Widgets2D{{widget(Widget2D::Shape::triangle, {10, 20}, {0, 10}, 0.5)}};
    EXPECT_EQ(evaluate(tf, 15.0, 0.0, 10.0).a, 0.5);  // apex
    EXPECT_EQ(evaluate(tf, 15.1, 0.0, 10.0).a, 0.0);  // beside the apex
    EXPECT_EQ(evaluate(tf, 17.5, 5.0, 10.0).a, 0.5);  // on the edge half way up (half width 2.5)
    EXPECT_EQ(evaluate(tf, 17.6, 5.0, 10.0).a, 0.0);
    EXPECT_EQ(evaluate(tf, 12.6, 5.0, 10.0).a, 0.5);
    EXPECT_EQ(evaluate(tf, 10.0, 10.0, 10.0).a, 0.5);   // base corner
    EXPECT_EQ(evaluate(tf, 15.0, 10.01, 10.0).a, 0.0);  // above the base
    // A flat triangle (g0 == g1) is its base row.
    const TransferFunction2D flat = Widgets2D{{widget(Widget2D::Shape::triangle, {10, 20}, {3, 3}, 0.5)}};
    EXPECT_EQ(evaluate(flat, 11.0, 3.0, 10.0).a, 0.5);
    EXPECT_EQ(evaluate(flat, 11.0, 3.1, 10.0).a, 0.0);
}

TEST(Widgets2D, OverlappingWidgetsCombineLikeSurfaces) {
    const TransferFunction2D tf = Widgets2D{{widget(Widget2D::Shape::rectangle, {0, 10}, {0, 10}, 0.5, {1, 0, 0}),
                                             widget(Widget2D::Shape::rectangle, {5, 15}, {0, 10}, 0.25, {0, 1, 0})}};
    const glm::dvec4 both = evaluate(tf, 7.0, 1.0, 10.0);
    EXPECT_NEAR(both.a, 1.0 - 0.5 * 0.75, 1e-15);
    EXPECT_NEAR(both.r, 0.5 / 0.75, 1e-15);
    EXPECT_NEAR(both.g, 0.25 / 0.75, 1e-15);
    EXPECT_EQ(evaluate(tf, 12.0, 1.0, 10.0), glm::dvec4(0.0, 1.0, 0.0, 0.25));
}

TransferFunction2D test_function() {
    IsovalueContours contours = one_surface(0.3, 0.9, 0.05, {1.0, 0.5, 0.0});
    contours.surfaces.push_back(one_surface(0.7, 0.4, 0.02, {0.0, 0.5, 1.0}).surfaces[0]);
    return contours;
}

TEST(ClassificationTable2D, EntriesMatchEvaluateWithCorrectedOpacity) {
    const TransferFunction2D tf = test_function();
    const double step = 0.5, unit = 2.0;
    const ClassificationTable2D table(tf, 0.0, 1.0, 8.0, step, unit, 101, 33);
    ASSERT_EQ(table.value_entries(), 101u);
    ASSERT_EQ(table.gradient_entries(), 33u);
    for (std::size_t m = 0; m < 33; ++m)
        for (std::size_t n = 0; n < 101; ++n) {
            // The table's own entry positions: value_min + width n / (entries - 1).
            const double value = static_cast<double>(n) / 100.0, gradient = 8.0 * static_cast<double>(m) / 32.0;
            const glm::dvec4 expected = evaluate(tf, value, gradient, 8.0);
            const glm::vec4& got = table.lookup(static_cast<float>(value), static_cast<float>(gradient));
            ASSERT_NEAR(got.a, corrected_opacity(expected.a, step, unit), 1e-6) << n << " " << m;
            ASSERT_NEAR(got.r, expected.r, 1e-6);
            ASSERT_NEAR(got.g, expected.g, 1e-6);
            ASSERT_NEAR(got.b, expected.b, 1e-6);
        }
    // Clamped at the borders, nearest inside.
    EXPECT_EQ(table.lookup(-5.0f, -1.0f), table.lookup(0.0f, 0.0f));
    EXPECT_EQ(table.lookup(5.0f, 100.0f), table.lookup(1.0f, 8.0f));
    EXPECT_EQ(table.lookup(0.3049f, 2.3f), table.lookup(0.30f, 2.25f));
}

TEST(ClassificationTable2D, DegenerateRangesAreWidened) {
    const ClassificationTable2D table(test_function(), 5.0, 5.0, 0.0, 1.0, 1.0, 16, 16);
    EXPECT_EQ(table.value_min(), 5.0);
    EXPECT_EQ(table.value_max(), 6.0);
    EXPECT_EQ(table.gradient_max(), 1.0);
}

TEST(ClassificationTable2D, TransparentOverTrueAndFalse) {
    // One rectangle over values [0.4, 0.6] x gradients [2, 4] in a table over [0,1] x [0,8].
    const TransferFunction2D tf = Widgets2D{{widget(Widget2D::Shape::rectangle, {0.4, 0.6}, {2, 4}, 0.5)}};
    const ClassificationTable2D table(tf, 0.0, 1.0, 8.0, 1.0, 1.0, 101, 81);
    EXPECT_TRUE(table.transparent_over(0.0f, 0.3f, 0.0f, 8.0f));
    EXPECT_TRUE(table.transparent_over(0.0f, 1.0f, 5.0f, 8.0f));
    EXPECT_TRUE(table.transparent_over(0.45f, 0.55f, 0.0f, 1.8f));
    EXPECT_FALSE(table.transparent_over(0.45f, 0.55f, 2.5f, 3.5f));
    EXPECT_FALSE(table.transparent_over(0.0f, 1.0f, 0.0f, 8.0f));
    EXPECT_FALSE(table.transparent_over(0.55f, 0.45f, 3.5f, 2.5f));  // reversed bounds are the same box
    // Conservative: a box ending one entry short of the rectangle still counts it.
    EXPECT_FALSE(table.transparent_over(0.0f, 0.39f, 2.5f, 3.5f));
    EXPECT_FALSE(table.transparent_over(0.45f, 0.55f, 0.0f, 1.9f));
}

TEST(ClassificationTable2D, TransparentOverIsConservative) {
    // Brute force: whenever transparent_over says true, every entry reachable from the box (plus one on each
    // side) has zero opacity.
    const ClassificationTable2D table(test_function(), 0.0, 1.0, 8.0, 1.0, 1.0, 41, 21);
    const std::size_t nv = table.value_entries(), ng = table.gradient_entries();
    auto entry_value = [&](std::size_t n) { return static_cast<float>(n) / static_cast<float>(nv - 1); };
    auto entry_gradient = [&](std::size_t m) { return 8.0f * static_cast<float>(m) / static_cast<float>(ng - 1); };
    int transparent_boxes = 0, opaque_boxes = 0;
    for (std::size_t n0 = 0; n0 < nv; n0 += 3)
        for (std::size_t n1 = n0; n1 < nv; n1 += 5)
            for (std::size_t m0 = 0; m0 < ng; m0 += 2)
                for (std::size_t m1 = m0; m1 < ng; m1 += 3) {
                    const bool claimed = table.transparent_over(entry_value(n0), entry_value(n1), entry_gradient(m0),
                                                                entry_gradient(m1));
                    bool all_zero = true;
                    for (std::size_t n = (n0 > 0 ? n0 - 1 : 0); n <= std::min(n1 + 1, nv - 1); ++n)
                        for (std::size_t m = (m0 > 0 ? m0 - 1 : 0); m <= std::min(m1 + 1, ng - 1); ++m)
                            if (table.lookup(entry_value(n), entry_gradient(m)).a > 0.0f) all_zero = false;
                    // O(1) but exact on entry boundaries: claims transparency exactly when it holds.
                    ASSERT_EQ(claimed, all_zero) << n0 << " " << n1 << " " << m0 << " " << m1;
                    (claimed ? transparent_boxes : opaque_boxes)++;
                }
    EXPECT_GT(transparent_boxes, 0);
    EXPECT_GT(opaque_boxes, 0);
}

TEST(ClassificationTable2D, FiniteForExtremeInputs) {
    const TransferFunction2D tf = RegionBoundaries{{{0.0, {1, 0, 0}, 0.5}, {1.0, {0, 1, 0}, 1.0}}};
    const ClassificationTable2D table(tf, 0.0, 1.0, 1e-30, 1e9, 1.0, 8, 8);
    for (float v : {-1e30f, 0.0f, 0.5f, 1e30f})
        for (float g : {0.0f, 1e-30f, 1e30f}) {
            const glm::vec4& e = table.lookup(v, g);
            for (int c = 0; c < 4; ++c)
                EXPECT_TRUE(std::isfinite(e[c]) && e[c] >= 0.0f && e[c] <= 1.0f);
        }
    EXPECT_EQ(table.lookup(0.5f, 1e-30f).a, 1.0f);  // opacity ~0.79, 1e9 unit distances: opaque
}

}  // namespace
}  // namespace volren
