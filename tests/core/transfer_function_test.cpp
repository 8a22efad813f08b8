#include <volren/core/classification_table.h>
#include <volren/core/transfer_function.h>

#include <cmath>

#include <gtest/gtest.h>

namespace volren {
namespace {

TransferFunction1D ramp_function() {
    TransferFunction1D function;
    function.points = {{10.0, {0, 0, 0}, 0.0}, {20.0, {1, 0.5, 0}, 0.5}, {30.0, {1, 1, 1}, 1.0}};
    return function;
}

TEST(TransferFunction, InterpolatesBetweenPointsAndClampsOutside) {
    const TransferFunction1D function = ramp_function();
    EXPECT_EQ(function.evaluate(0.0), glm::dvec4(0, 0, 0, 0));
    EXPECT_EQ(function.evaluate(15.0), glm::dvec4(0.5, 0.25, 0, 0.25));
    EXPECT_EQ(function.evaluate(25.0), glm::dvec4(1, 0.75, 0.5, 0.75));
    EXPECT_EQ(function.evaluate(99.0), glm::dvec4(1, 1, 1, 1));
    EXPECT_EQ(function.evaluate(std::nan("")), glm::dvec4(0.0));
}

TEST(TransferFunction, RepeatedValueIsAHardStep) {
    TransferFunction1D function;
    function.points = {{0.0, {0, 0, 0}, 0.0}, {50.0, {0, 0, 0}, 0.0}, {50.0, {1, 1, 1}, 1.0}, {100.0, {1, 1, 1}, 1.0}};
    EXPECT_EQ(function.evaluate(49.999).a, 0.0);
    EXPECT_EQ(function.evaluate(50.0).a, 1.0);
}

TEST(TransferFunction, GreyDetection) {
    EXPECT_FALSE(ramp_function().is_grey());
    TransferFunction1D grey;
    grey.points = {{0.0, {0.3, 0.3, 0.3}, 0.1}};
    EXPECT_TRUE(grey.is_grey());
}

TEST(OpacityCorrection, MatchesTheClosedForm) {
    for (double alpha : {0.01, 0.3, 0.9})
        for (double ratio : {0.125, 0.5, 1.0, 2.0, 7.0})
            EXPECT_NEAR(corrected_opacity(alpha, ratio * 2.0, 2.0), 1.0 - std::pow(1.0 - alpha, ratio), 1e-15);
}

TEST(OpacityCorrection, TinyAlphaDoesNotRoundToZero) {
    // 1 - (1 - 1e-12)^1e-3 evaluated naively is 0 or garbage in double; the expm1/log1p form keeps 1e-15.
    const double corrected = corrected_opacity(1e-12, 1e-3, 1.0);
    EXPECT_GT(corrected, 0.0);
    EXPECT_NEAR(corrected / 1e-15, 1.0, 1e-9);
}

TEST(OpacityCorrection, EdgeCasesStayInUnitInterval) {
    EXPECT_EQ(corrected_opacity(1.0, 1e-9, 1.0), 1.0);
    EXPECT_EQ(corrected_opacity(0.0, 100.0, 1.0), 0.0);
    EXPECT_EQ(corrected_opacity(0.5, 0.0, 1.0), 0.0);
    EXPECT_NEAR(corrected_opacity(0.5, 1e6, 1e-6), 1.0, 0.0);
    EXPECT_GE(corrected_opacity(0.999999, 1e-6, 1e6), 0.0);
}

TEST(ClassificationTable, EntriesHoldColourAndCorrectedOpacity) {
    const TransferFunction1D function = ramp_function();
    const ClassificationTable table(function, 0.0, 40.0, 0.5, 4001);
    const glm::vec4 entry = table.lookup(20.0f);
    EXPECT_NEAR(entry.r, 1.0f, 1e-6);
    EXPECT_NEAR(entry.g, 0.5f, 1e-6);
    EXPECT_NEAR(entry.a, 1.0 - std::sqrt(0.5), 1e-6);
    EXPECT_EQ(table.lookup(-100.0f).a, 0.0f);
    EXPECT_EQ(table.lookup(1e30f).a, 1.0f);
}

TEST(ClassificationTable, LookupErrorIsBoundedForSixteenBitData) {
    TransferFunction1D function;
    function.points = {{0.0, {1, 1, 1}, 0.0}, {65535.0, {1, 1, 1}, 1.0}};
    const std::size_t entries = ClassificationTable::recommended_entries(0.0, 65535.0, true);
    EXPECT_EQ(entries, 65536u);
    const ClassificationTable table(function, 0.0, 65535.0, 1.0, entries);
    // One entry per value: the nearest entry is the exact value for integer samples.
    for (float v : {0.0f, 1.0f, 1234.0f, 40000.0f, 65535.0f})
        EXPECT_NEAR(table.lookup(v).a, v / 65535.0f, 1e-6f);
}

TEST(ClassificationTable, DegenerateRangeIsWidened) {
    const ClassificationTable table(ramp_function(), 20.0, 20.0, 1.0, 4096);
    EXPECT_NEAR(table.lookup(20.0f).a, 0.5f, 1e-6f);
    EXPECT_EQ(table.value_max(), 21.0);
}

TEST(ClassificationTable, RecommendedEntriesNeverStretchAByteTable) {
    EXPECT_EQ(ClassificationTable::recommended_entries(0.0, 255.0, true), 4096u);
    EXPECT_EQ(ClassificationTable::recommended_entries(0.0, 3.0, true), 4096u);
    EXPECT_EQ(ClassificationTable::recommended_entries(-1e30, 1e30, false), 65536u);
}

}  // namespace
}  // namespace volren
