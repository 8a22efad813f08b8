#include <volren/core/gradient.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace volren {
namespace {

// v = 2x + 3y - 5z in world units, sampled on an anisotropic, off-origin grid.
Volume linear_volume(glm::dvec3 spacing) {
    Volume volume({6, 5, 4}, ScalarType::float32, spacing, {100.0, -7.0, 0.25});
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 6; ++i) {
                const glm::dvec3 p = volume.world_position(i, j, k);
                volume.set_value(i, j, k, 2.0 * p.x + 3.0 * p.y - 5.0 * p.z);
            }
    return volume;
}

constexpr GradientOperator all_operators[] = {GradientOperator::central, GradientOperator::sobel,
                                              GradientOperator::zucker_hummel};

class LinearFieldGradient : public ::testing::TestWithParam<GradientOperator> {};

TEST_P(LinearFieldGradient, IsExactInWorldUnitsEverywhere) {
    const Volume volume = linear_volume({0.5, 2.0, 0.1});
    const auto gradients = compute_gradients(volume, GetParam());
    for (const glm::vec3& g : gradients) {
        EXPECT_NEAR(g.x, 2.0f, 2e-3f);
        EXPECT_NEAR(g.y, 3.0f, 2e-3f);
        EXPECT_NEAR(g.z, -5.0f, 2e-3f);
    }
}

INSTANTIATE_TEST_SUITE_P(Operators, LinearFieldGradient,
                         ::testing::Values(GradientOperator::central, GradientOperator::sobel,
                                           GradientOperator::zucker_hummel));

TEST(Gradient, ConstantVolumeHasZeroGradient) {
    Volume volume({3, 3, 3}, ScalarType::uint8);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                volume.set_value(i, j, k, 7);
    for (GradientOperator op : all_operators)
        for (const glm::vec3& g : compute_gradients(volume, op))
            EXPECT_EQ(g, glm::vec3(0.0f));
}

TEST(Gradient, SingleVoxelAxisGivesZeroComponent) {
    Volume volume({4, 1, 4}, ScalarType::float32);
    for (int k = 0; k < 4; ++k)
        for (int i = 0; i < 4; ++i)
            volume.set_value(i, 0, k, i);
    for (GradientOperator op : all_operators)
        for (const glm::vec3& g : compute_gradients(volume, op)) {
            EXPECT_NEAR(g.x, 1.0f, 1e-6f);
            EXPECT_EQ(g.y, 0.0f);
            EXPECT_EQ(g.z, 0.0f);
        }
}

TEST(Gradient, NonFiniteNeighboursGiveZeroNotNan) {
    Volume volume({5, 5, 5}, ScalarType::float32);
    volume.set_value(2, 2, 2, std::numeric_limits<double>::quiet_NaN());
    volume.set_value(0, 0, 0, std::numeric_limits<double>::infinity());
    volume.set_value(4, 4, 4, 3e38);
    volume.set_value(3, 4, 4, -3e38);
    for (GradientOperator op : all_operators)
        for (const glm::vec3& g : compute_gradients(volume, op)) {
            EXPECT_TRUE(std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(g.z));
        }
    const auto gradients = compute_gradients(volume, GradientOperator::central);
    EXPECT_EQ(gradients[volume.index(1, 2, 2)], glm::vec3(0.0f));
}

TEST(Gradient, SobelSmoothsAcrossTheAxis) {
    // A single bright voxel: central differences see it only along the axes through it, Sobel also diagonally.
    Volume volume({5, 5, 5}, ScalarType::float32);
    volume.set_value(2, 2, 2, 16.0);
    const auto central = compute_gradients(volume, GradientOperator::central);
    const auto sobel = compute_gradients(volume, GradientOperator::sobel);
    EXPECT_EQ(central[volume.index(1, 3, 2)].x, 0.0f);
    EXPECT_NEAR(sobel[volume.index(1, 3, 2)].x, 16.0f * 2.0f / (16.0f * 2.0f), 1e-6f);
    EXPECT_NEAR(sobel[volume.index(1, 2, 2)].x, 16.0f * 4.0f / (16.0f * 2.0f), 1e-6f);
}

// An independent per-voxel evaluation of the weighted operators (thesis section 5.3; Sobel's and Zucker-Hummel's
// 3x3 cross weights w(d1, d2)): g_axis = sum w * (v(+) - v(-)) / (sum w * distance * spacing), indices clamped.
glm::dvec3 weighted_oracle(const Volume& v, int i, int j, int k, double (*w)(int, int)) {
    const glm::ivec3 n = v.dims();
    auto at = [&](int x, int y, int z) {
        return v.value(std::clamp(x, 0, n.x - 1), std::clamp(y, 0, n.y - 1), std::clamp(z, 0, n.z - 1));
    };
    glm::dvec3 g(0.0);
    const int c[3] = {i, j, k};
    for (int axis = 0; axis < 3; ++axis) {
        const int minus = std::max(c[axis] - 1, 0), plus = std::min(c[axis] + 1, n[axis] - 1);
        if (plus == minus) continue;
        double sum = 0.0, total = 0.0;
        for (int d1 = -1; d1 <= 1; ++d1)
            for (int d2 = -1; d2 <= 1; ++d2) {
                int p[3] = {i, j, k}, m[3] = {i, j, k};
                p[axis] = plus;
                m[axis] = minus;
                p[(axis + 1) % 3] += d1;
                m[(axis + 1) % 3] += d1;
                p[(axis + 2) % 3] += d2;
                m[(axis + 2) % 3] += d2;
                sum += w(d1, d2) * (at(p[0], p[1], p[2]) - at(m[0], m[1], m[2]));
                total += w(d1, d2);
            }
        g[axis] = sum / (total * (plus - minus) * v.spacing()[axis]);
    }
    return g;
}

TEST(Gradient, WeightedOperatorsMatchAPerVoxelEvaluationEverywhere) {
    Volume volume({7, 5, 4}, ScalarType::float32, {0.5, 2.0, 1.5});
    unsigned state = 12345u;
    for (std::size_t n = 0; n < volume.voxel_count(); ++n) {
        state = state * 1664525u + 1013904223u;  // a fixed LCG: the same "random" volume on every run
        volume.set_value(static_cast<int>(n % 7), static_cast<int>(n / 7 % 5), static_cast<int>(n / 35),
                         (state >> 8) % 1000 / 10.0);
    }
    double (*sobel)(int, int) = [](int a, int b) { return (a == 0 ? 2.0 : 1.0) * (b == 0 ? 2.0 : 1.0); };
    double (*zucker_hummel)(int, int) = [](int a, int b) { return 1.0 / std::sqrt(1.0 + a * a + b * b); };
    const auto sobel_gradients = compute_gradients(volume, GradientOperator::sobel);
    const auto zh_gradients = compute_gradients(volume, GradientOperator::zucker_hummel);
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 7; ++i)
                for (int axis = 0; axis < 3; ++axis) {
                    EXPECT_NEAR(sobel_gradients[volume.index(i, j, k)][axis],
                                weighted_oracle(volume, i, j, k, sobel)[axis], 1e-4)
                        << "sobel at " << i << "," << j << "," << k << " axis " << axis;
                    EXPECT_NEAR(zh_gradients[volume.index(i, j, k)][axis],
                                weighted_oracle(volume, i, j, k, zucker_hummel)[axis], 1e-4)
                        << "zucker_hummel at " << i << "," << j << "," << k << " axis " << axis;
                }
}

TEST(Gradient, ZuckerHummelWeightsNeighboursByDistanceFromTheAxis) {
    // A single bright voxel seen from its x neighbours: the face pair weighs 1, an edge pair 1/sqrt(2), a corner
    // pair 1/sqrt(3), all over the total weight W = 1 + 4/sqrt(2) + 4/sqrt(3) and the 2-voxel distance.
    Volume volume({5, 5, 5}, ScalarType::float32, {0.5, 1.0, 1.0});
    volume.set_value(2, 2, 2, 1.0);
    const auto g = compute_gradients(volume, GradientOperator::zucker_hummel);
    const double total = 1.0 + 4.0 / std::sqrt(2.0) + 4.0 / std::sqrt(3.0);
    const double scale = 1.0 / (total * 2.0 * 0.5);
    EXPECT_NEAR(g[volume.index(1, 2, 2)].x, 1.0 * scale, 1e-6);
    EXPECT_NEAR(g[volume.index(1, 3, 2)].x, scale / std::sqrt(2.0), 1e-6);
    EXPECT_NEAR(g[volume.index(1, 3, 3)].x, scale / std::sqrt(3.0), 1e-6);
    EXPECT_NEAR(g[volume.index(3, 1, 3)].x, -scale / std::sqrt(3.0), 1e-6);
    EXPECT_EQ(g[volume.index(2, 2, 2)].x, 0.0f);
}

TEST(Gradient, ZuckerHummelNanNeighbourGivesZero) {
    // A linear ramp with one NaN voxel: every voxel whose 3x3x3 stencil reaches it gets a zero gradient (a corner
    // neighbour included), the others keep the exact slope.
    Volume volume({6, 6, 6}, ScalarType::float32);
    for (int k = 0; k < 6; ++k)
        for (int j = 0; j < 6; ++j)
            for (int i = 0; i < 6; ++i)
                volume.set_value(i, j, k, 2.0 * i);
    volume.set_value(2, 2, 2, std::numeric_limits<double>::quiet_NaN());
    const auto g = compute_gradients(volume, GradientOperator::zucker_hummel);
    EXPECT_EQ(g[volume.index(1, 1, 1)], glm::vec3(0.0f));  // corner neighbour
    EXPECT_EQ(g[volume.index(3, 2, 2)], glm::vec3(0.0f));  // face neighbour
    EXPECT_EQ(g[volume.index(2, 3, 3)], glm::vec3(0.0f));  // the NaN enters the y and z differences only
    EXPECT_NEAR(g[volume.index(4, 4, 4)].x, 2.0f, 1e-6f);  // out of reach
    EXPECT_EQ(g[volume.index(4, 4, 4)].y, 0.0f);
    for (const glm::vec3& v : g)
        EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
}

TEST(Gradient, ZuckerHummelNameRoundTrips) {
    EXPECT_EQ(to_string(GradientOperator::zucker_hummel), "zucker_hummel");
    EXPECT_EQ(parse_gradient_operator("zucker_hummel"), GradientOperator::zucker_hummel);
    EXPECT_EQ(parse_gradient_operator("zucker-hummel"), std::nullopt);
}

}  // namespace
}  // namespace volren
