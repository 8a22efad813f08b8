#pragma once
// Test support: comparisons of rendered images shared by the renderer, GL and stability tests.

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/common.hpp>
#include <gtest/gtest.h>

#include <volren/core/image.h>

namespace volren::test {

/// RMSE over the RGB channels of two images of the same size (the library's rgb_rmse).
inline double rmse(const Image& a, const Image& b) {
    return rgb_rmse(a, b);
}

/// The largest absolute difference of any channel, alpha included.
inline double max_abs_difference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t n = 0; n < a.pixels().size(); ++n)
        for (int c = 0; c < 4; ++c)
            worst = std::max(worst, double(std::abs(a.pixels()[n][c] - b.pixels()[n][c])));
    return worst;
}

/// Success when every channel of every pixel is finite and in [0,1]; otherwise names the first bad one.
inline ::testing::AssertionResult finite_unit(const Image& image) {
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x)
            for (int c = 0; c < 4; ++c) {
                const float v = image.at(x, y)[c];
                if (!std::isfinite(v) || v < 0.0f || v > 1.0f)
                    return ::testing::AssertionFailure() << "pixel " << x << "," << y << " channel " << c << " = " << v;
            }
    return ::testing::AssertionSuccess();
}

/// For a failed comparison: writes NAME.expected.png, NAME.actual.png and NAME.diff.png (|expected - actual| per
/// channel times gain, opaque) into the working directory (the test's build directory, next to its log), and
/// returns a message naming them.
inline std::string write_comparison_images(const std::string& name, const Image& expected, const Image& actual,
                                           float gain = 4.0f) {
    Image diff(actual.width(), actual.height());
    for (std::size_t n = 0; n < diff.pixels().size() && n < expected.pixels().size(); ++n) {
        const glm::vec4 d = glm::abs(expected.pixels()[n] - actual.pixels()[n]) * gain;
        diff.pixels()[n] = glm::vec4(glm::vec3(d), 1.0f);
    }
    write_image(expected, name + ".expected.png");
    write_image(actual, name + ".actual.png");
    write_image(diff, name + ".diff.png");
    return "wrote " + name + ".expected.png, " + name + ".actual.png and " + name + ".diff.png (difference x" +
           std::to_string(int(gain)) + ")";
}

}  // namespace volren::test
