// rgb_rmse, the metric of every image test and of sampling.max_error, against values computed by hand.

#include <volren/core/image.h>

#include <cmath>

#include <gtest/gtest.h>

#include <volren/core/error.h>

namespace volren {
namespace {

TEST(RgbRmse, IdenticalImagesAreZero) {
    Image a(3, 2, {0.3f, 0.6f, 0.9f, 0.5f});
    a.at(2, 1) = {1.0f, 0.0f, 0.25f, 1.0f};
    EXPECT_EQ(rgb_rmse(a, a), 0.0);
}

TEST(RgbRmse, OneChannelOffsetEverywhere) {
    // Every red value 0.3 higher, green and blue equal: sqrt((0.3^2 * 4 pixels) / (3 channels * 4 pixels))
    // = 0.3 / sqrt(3) = 0.173205...
    const Image a(2, 2, {0.1f, 0.5f, 0.5f, 1.0f});
    const Image b(2, 2, {0.4f, 0.5f, 0.5f, 1.0f});
    EXPECT_NEAR(rgb_rmse(a, b), 0.3 / std::sqrt(3.0), 1e-7);  // 1e-7: 0.1f and 0.4f are not exact in float
    EXPECT_EQ(rgb_rmse(a, b), rgb_rmse(b, a));                // symmetric
}

TEST(RgbRmse, OnePixelOfMany) {
    // One pixel of 10 x 10 differs by 1 in green and 0.5 in blue: sqrt((1 + 0.25) / 300) = 0.0645497...
    const Image a(10, 10, {0.0f, 0.0f, 0.0f, 1.0f});
    Image b = a;
    b.at(7, 3) = {0.0f, 1.0f, 0.5f, 1.0f};
    EXPECT_NEAR(rgb_rmse(a, b), std::sqrt(1.25 / 300.0), 1e-12);  // every value exact in float: only rounding
}

TEST(RgbRmse, AlphaIsNotCounted) {
    // image.h: "alpha not counted".
    const Image a(4, 1, {0.2f, 0.2f, 0.2f, 0.0f});
    const Image b(4, 1, {0.2f, 0.2f, 0.2f, 1.0f});
    EXPECT_EQ(rgb_rmse(a, b), 0.0);
}

TEST(RgbRmse, ImagesOfDifferentSizesAreRefused) {
    EXPECT_THROW(rgb_rmse(Image(2, 2), Image(2, 3)), Error);
    // The same pixel count in another shape is a different image too.
    EXPECT_THROW(rgb_rmse(Image(2, 3), Image(3, 2)), Error);
}

TEST(RgbRmse, EmptyImagesAreZero) {
    EXPECT_EQ(rgb_rmse(Image(), Image()), 0.0);
}

}  // namespace
}  // namespace volren
