// The image tests' comparison rule (image_compare.h) on a real reference: identical images pass; a deliberate local
// bug, 100 pixels (a 10 x 10 block, 0.15% of 256 x 256) brightened by 0.07 in every colour channel, fails the GL
// limits. The same bug passed the former limits, which the GL cases used until they were measured (RMSE 0.0027 under
// 0.003, max 0.07 under 0.15, 0.15% of the pixels under 0.2%): asserted too, so that the hole is stated, not assumed.

#include "image_compare.h"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

namespace volren::test {
namespace {

OIIO::ImageBuf reference_image() {
    OIIO::ImageBuf image(std::string(VOLREN_REFERENCE_DIR) + "/engine_like_gl3d.png");
    EXPECT_TRUE(image.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << image.geterror();
    return image;
}

/// A copy with a width x height block at (x0, y0) brightened by amount in the first colour_channels (clamped at 1).
OIIO::ImageBuf with_block(const OIIO::ImageBuf& reference, int x0, int y0, int width, int height, float amount,
                          int colour_channels = 3) {
    OIIO::ImageBuf image;
    image.copy(reference);
    colour_channels = std::min(colour_channels, image.nchannels());
    for (int y = y0; y < y0 + height; ++y)
        for (int x = x0; x < x0 + width; ++x) {
            float pixel[4] = {};
            image.getpixel(x, y, pixel, 4);
            for (int c = 0; c < colour_channels; ++c)
                pixel[c] = std::min(1.0f, pixel[c] + amount);
            image.setpixel(x, y, pixel, 4);
        }
    return image;
}

const ImageLimits gl_limits{GL_RMSE, GL_MAX_ABS, PIXEL_THRESHOLD, GL_FAIL_FRACTION};
const ImageLimits former_limits{DEFAULT_RMSE, DEFAULT_MAX_ABS, PIXEL_THRESHOLD, DEFAULT_FAIL_FRACTION};

TEST(ImageCompare, IdenticalImagesPass) {
    const OIIO::ImageBuf reference = reference_image();
    const ImageComparison comparison = compare_images(reference, reference, gl_limits);
    EXPECT_TRUE(comparison.pass);
    EXPECT_EQ(comparison.results.rms_error, 0.0);
    EXPECT_EQ(comparison.results.nfail, 0u);
}

TEST(ImageCompare, AHundredPixelLocalBugFailsTheGlLimits) {
    const OIIO::ImageBuf reference = reference_image();
    ASSERT_EQ(reference.spec().width, 256);
    // The block's place: the image's centre, on the engine (dark background would clamp nothing either way).
    const OIIO::ImageBuf actual = with_block(reference, 123, 123, 10, 10, 0.07f);
    const ImageComparison gl = compare_images(actual, reference, gl_limits);
    EXPECT_EQ(gl.results.nfail, 100u);  // every changed pixel is over 3/255, and no other
    EXPECT_FALSE(gl.pass) << "rmse " << gl.results.rms_error << ", max " << gl.results.maxerror << ", fraction "
                          << gl.fail_fraction;
    EXPECT_TRUE(compare_images(actual, reference, former_limits).pass) << "the former limits' hole is closed";
}

TEST(ImageCompare, ADozenNoisyEdgePixelsPassTheGlLimits) {
    // The margin the GL limits keep: 12 pixels (a 3 x 4 block) off by 0.04 pass.
    const OIIO::ImageBuf reference = reference_image();
    const OIIO::ImageBuf actual = with_block(reference, 40, 40, 3, 4, 0.04f, 1);
    EXPECT_TRUE(compare_images(actual, reference, gl_limits).pass);
}

}  // namespace
}  // namespace volren::test
