// The prepared volume every renderer reads: the range, the float voxels, the gradients once.
#include <gtest/gtest.h>

#include <volren/core/generators.h>
#include <volren/core/prepared_volume.h>

namespace volren {
namespace {

std::shared_ptr<const Volume> ramp(ScalarType type) {
    GeneratorOptions options;
    options.dims = {6, 5, 4};
    options.type = type;
    return std::make_shared<const Volume>(generate("ramp", options));
}

TEST(PreparedVolume, SixteenBitVoxelsAreCopiedAsFloatAndFloatOnesAreReadInPlace) {
    const auto int16 = ramp(ScalarType::int16);
    const PreparedVolume prepared(int16);
    ASSERT_NE(prepared.float_voxels(), nullptr);
    for (std::size_t n = 0; n < int16->voxel_count(); ++n)
        EXPECT_EQ(prepared.float_voxels()[n], static_cast<float>(int16->value(n)));
    EXPECT_EQ(prepared.stages().size(), 2u) << "value_range, float_conversion";

    const auto float32 = ramp(ScalarType::float32);
    EXPECT_EQ(PreparedVolume(float32).float_voxels(), float32->data<float>().data()) << "no copy";
    EXPECT_EQ(PreparedVolume(ramp(ScalarType::uint8)).float_voxels(), nullptr) << "uint8 is read directly";
}

TEST(PreparedVolume, GradientsAreComputedOnceWithTheirLargestMagnitude) {
    const auto volume = ramp(ScalarType::float32);
    PreparedVolume prepared(volume);
    EXPECT_FALSE(prepared.has_gradients());
    EXPECT_EQ(prepared.max_gradient_magnitude(), 0.0f);
    prepared.prepare_gradients(GradientOperator::central);
    ASSERT_TRUE(prepared.has_gradients());
    // Computed independently: the operator over the same volume.
    const std::vector<glm::vec3> direct = compute_gradients(*volume, GradientOperator::central);
    ASSERT_EQ(prepared.gradients().size(), direct.size());
    float largest = 0.0f;
    for (std::size_t n = 0; n < direct.size(); ++n) {
        EXPECT_EQ(prepared.gradients()[n], direct[n]);
        largest = std::max(largest, glm::length(direct[n]));
    }
    EXPECT_EQ(prepared.max_gradient_magnitude(), largest);
    const glm::vec3* before = prepared.gradients().data();
    prepared.prepare_gradients(GradientOperator::sobel);
    EXPECT_EQ(prepared.gradients().data(), before) << "a second call keeps the first gradients";
}

TEST(PreparedVolume, TheRangeIsTheVolumesFiniteRange) {
    const auto volume = ramp(ScalarType::uint16);
    EXPECT_EQ(PreparedVolume(volume).statistics().min, volume->statistics().min);
    EXPECT_EQ(PreparedVolume(volume).statistics().max, volume->statistics().max);
}

}  // namespace
}  // namespace volren
