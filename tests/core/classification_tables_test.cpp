// The shared classification tables: built as each table type builds itself, rebuilt with a new revision.
#include <gtest/gtest.h>

#include <volren/core/classification_tables.h>

namespace volren {
namespace {

TransferFunction1D ramp() {
    TransferFunction1D function;
    function.points = {{10.0, {1.0, 0.0, 0.0}, 0.0}, {200.0, {0.0, 1.0, 1.0}, 0.7}};
    function.opacity_unit_distance = 2.0;
    return function;
}

TEST(ClassificationTables, PostHoldsTheStepCorrectedTableAndItsMapping) {
    const ClassificationDomain domain{0.0, 255.0, true, 0.0f};
    const ClassificationTables tables(ramp(), std::nullopt, std::nullopt, {Classification::post}, domain, 0.5);
    ASSERT_TRUE(tables.table_1d());
    EXPECT_FALSE(tables.table_2d() || tables.preintegration() || tables.base_table_1d());
    // Built independently, entry for entry.
    const ClassificationTable direct(ramp(), 0.0, 255.0, 0.5, ClassificationTable::recommended_entries(0, 255, true));
    ASSERT_EQ(tables.table_1d()->size(), direct.size());
    for (std::size_t n = 0; n < direct.size(); ++n)
        EXPECT_EQ(tables.table_1d()->entry(n), direct.entry(n));
    // The mapping the shaders apply: (entries - 1) / range, in float.
    const TableIndex index = tables.table_1d()->index_mapping();
    EXPECT_EQ(index.minimum, 0.0f);
    EXPECT_EQ(index.scale, static_cast<float>((direct.size() - 1) / 255.0));
    EXPECT_EQ(index.last, static_cast<float>(direct.size() - 1));
    // Entry n holds the opacity of 1 - (1 - alpha)^(step / unit distance) (Max 1995): at the top, alpha 0.7.
    EXPECT_NEAR(tables.table_1d()->lookup(255.0f).a, 1.0 - std::pow(0.3, 0.25), 1e-6);
    EXPECT_EQ(tables.revision(), 1u);
}

TEST(ClassificationTables, MaximumIntensityKeepsTheFunctionsOwnOpacity) {
    const ClassificationTables tables(ramp(), std::nullopt, std::nullopt,
                                      {Classification::post, Optics::maximum_intensity}, {0.0, 255.0, true, 0.0f}, 0.5);
    EXPECT_NEAR(tables.table_1d()->lookup(255.0f).a, 0.7, 1e-6);
}

TEST(ClassificationTables, PreClassificationReadsTheBaseTablesAndAStepRatio) {
    const ClassificationTables tables(ramp(), std::nullopt, std::nullopt,
                                      {Classification::pre, Optics::emission_absorption, true},
                                      {0.0, 255.0, true, 0.0f}, 0.5);
    EXPECT_FALSE(tables.table_1d());
    ASSERT_TRUE(tables.base_table_1d());
    EXPECT_NEAR(tables.base_table_1d()->lookup(255.0f).a, 0.7, 1e-6);
    EXPECT_DOUBLE_EQ(tables.opacity_step_ratio(), 0.25);
}

TEST(ClassificationTables, ANewFunctionOrStepRebuildsWithANewRevision) {
    ClassificationTables tables(ramp(), std::nullopt, std::nullopt, {Classification::preintegrated},
                                {0.0, 255.0, true, 0.0f}, 0.5);
    ASSERT_TRUE(tables.preintegration());
    EXPECT_EQ(tables.preintegration()->step_world(), 0.5);
    tables.set_step(0.25);
    EXPECT_EQ(tables.revision(), 2u);
    EXPECT_EQ(tables.preintegration()->step_world(), 0.25);
    TransferFunction1D opaque = ramp();
    opaque.points[1].alpha = 1.0;
    tables.set_transfer_functions(opaque, std::nullopt, std::nullopt);
    EXPECT_EQ(tables.revision(), 3u);
    EXPECT_EQ(tables.function_1d().points[1].alpha, 1.0);
    EXPECT_EQ(tables.preintegration()->step_world(), 0.25) << "the step stays";
}

TEST(ClassificationTables, TwoDimensionalTablesSpanTheLargestGradient) {
    const TransferFunction2D contours = IsovalueContours{{{100.0, {1.0, 1.0, 1.0}, 0.5, 1.0}}};
    const ClassificationTables tables(ramp(), contours, std::nullopt,
                                      {Classification::post, Optics::emission_absorption, true},
                                      {0.0, 255.0, true, 40.0f}, 0.5);
    ASSERT_TRUE(tables.table_2d());
    ASSERT_TRUE(tables.base_table_2d());
    EXPECT_EQ(tables.table_2d()->gradient_max(), 40.0);
    const TableIndex gradient = tables.table_2d()->gradient_mapping();
    EXPECT_EQ(gradient.scale, static_cast<float>((tables.table_2d()->gradient_entries() - 1) / 40.0));
}

}  // namespace
}  // namespace volren
