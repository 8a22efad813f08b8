// The CPU raycaster's vectorised trilinear reconstructions (8-bit scalars, vec3 gradients) against the scalar code
// they replace: the same value bit for bit, at every position tried, for grids with and without a 1-voxel axis.
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "reconstruction.h"

namespace volren::cpu {
namespace {

bool same_bits(float a, float b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

struct Case {
    glm::ivec3 dims;
};

class TrilinearLanes : public testing::TestWithParam<Case> {};

TEST_P(TrilinearLanes, MatchScalarCodeBitForBit) {
    const SampleGrid grid(GetParam().dims);
    const std::size_t count = static_cast<std::size_t>(grid.dims.x) * grid.dims.y * grid.dims.z;
    std::mt19937 random(7);
    std::uniform_int_distribution<int> byte(0, 255);
    std::uniform_real_distribution<float> component(-300.0f, 300.0f);
    std::vector<std::uint8_t> voxels(count);
    std::vector<glm::vec3> gradients(count);
    for (std::size_t n = 0; n < count; ++n) {
        voxels[n] = static_cast<std::uint8_t>(byte(random));
        gradients[n] = {component(random), component(random), component(random)};
    }
    // Positions anywhere in the grid, on its faces and a little outside it (locate clamps them in).
    std::uniform_real_distribution<float> unit(-0.05f, 1.05f);
    for (int trial = 0; trial < 20000; ++trial) {
        const glm::vec3 p = glm::vec3(unit(random), unit(random), unit(random)) * grid.max_position;
        const auto footprint = locate<FilterKind::trilinear>(grid, p);
        const float value = reconstruct<float, FilterKind::trilinear>(voxels.data(), grid, footprint);
        const float scalar_value =
            reconstruct_trilinear<float>(voxels.data(), grid, footprint.base, footprint.fraction);
        ASSERT_TRUE(same_bits(value, scalar_value)) << "value at " << p.x << ", " << p.y << ", " << p.z;
        const glm::vec3 gradient = reconstruct<glm::vec3, FilterKind::trilinear>(gradients.data(), grid, footprint);
        const glm::vec3 scalar_gradient =
            reconstruct_trilinear<glm::vec3>(gradients.data(), grid, footprint.base, footprint.fraction);
        for (int axis = 0; axis < 3; ++axis)
            ASSERT_TRUE(same_bits(gradient[axis], scalar_gradient[axis]))
                << "gradient " << axis << " at " << p.x << ", " << p.y << ", " << p.z;
    }
}

INSTANTIATE_TEST_SUITE_P(Grids, TrilinearLanes,
                         testing::Values(Case{{9, 7, 5}}, Case{{1, 6, 4}}, Case{{5, 1, 3}}, Case{{4, 3, 1}},
                                         Case{{2, 2, 2}}, Case{{1, 1, 1}}));

}  // namespace
}  // namespace volren::cpu
