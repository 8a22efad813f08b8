#include <volren/core/volume.h>

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include <volren/core/error.h>

namespace volren {
namespace {

TEST(Volume, StoresXFastestWithWorldPositions) {
    Volume volume({3, 4, 5}, ScalarType::uint16, {0.5, 1.0, 2.0}, {10.0, -3.0, 1e6});
    EXPECT_EQ(volume.voxel_count(), 60u);
    EXPECT_EQ(volume.size_bytes(), 120u);
    EXPECT_EQ(volume.index(1, 2, 3), 1u + 3u * (2u + 4u * 3u));
    volume.set_value(2, 3, 4, 65535.0);
    EXPECT_EQ(volume.data<std::uint16_t>()[volume.index(2, 3, 4)], 65535);
    EXPECT_EQ(volume.world_position(2, 3, 4), glm::dvec3(11.0, 0.0, 1e6 + 8.0));
    EXPECT_EQ(volume.bounds_min(), glm::dvec3(10.0, -3.0, 1e6));
    EXPECT_EQ(volume.bounds_max(), glm::dvec3(11.0, 0.0, 1e6 + 8.0));
}

TEST(Volume, IntegerStoresRoundAndClamp) {
    Volume volume({2, 1, 1}, ScalarType::int16);
    volume.set_value(0, 0, 0, 1e9);
    volume.set_value(1, 0, 0, -2.6);
    EXPECT_EQ(volume.value(0, 0, 0), 32767.0);
    EXPECT_EQ(volume.value(1, 0, 0), -3.0);
}

TEST(Volume, RejectsBadDimsSpacingAndOverflow) {
    EXPECT_THROW(Volume({0, 4, 4}, ScalarType::uint8), Error);
    EXPECT_THROW(Volume({4, -1, 4}, ScalarType::uint8), Error);
    EXPECT_THROW(Volume({4, 4, 4}, ScalarType::uint8, {1.0, 0.0, 1.0}), Error);
    EXPECT_THROW(Volume({4, 4, 4}, ScalarType::uint8, {1.0, std::nan(""), 1.0}), Error);
    EXPECT_FALSE(volume_size_bytes({1 << 30, 1 << 30, 1 << 30}, ScalarType::float32).has_value());
    EXPECT_THROW(Volume({1 << 30, 1 << 30, 1 << 30}, ScalarType::float32), Error);
}

TEST(Volume, StatisticsSkipNanAndInf) {
    Volume volume({4, 1, 1}, ScalarType::float32);
    auto data = volume.data<float>();
    data[0] = 1e-30f;
    data[1] = std::numeric_limits<float>::quiet_NaN();
    data[2] = std::numeric_limits<float>::infinity();
    data[3] = 1e30f;
    const VolumeStatistics stats = volume.statistics();
    EXPECT_EQ(stats.nan_count, 1u);
    EXPECT_EQ(stats.inf_count, 1u);
    EXPECT_EQ(stats.finite_count, 2u);
    EXPECT_FLOAT_EQ(stats.min, 1e-30f);
    EXPECT_FLOAT_EQ(stats.max, 1e30f);
}

// Integer volumes take a vectorised min-max: checked against values placed at chosen voxels (the extremes of the
// type among them, and away from the first and last voxel, where a reduction's remainder loop runs).
TEST(Volume, IntegerStatisticsFindTheExtremes) {
    for (const ScalarType type : {ScalarType::uint8, ScalarType::uint16, ScalarType::int16}) {
        SCOPED_TRACE(std::string(to_string(type)));
        Volume volume({37, 5, 3}, type);
        for (std::size_t n = 0; n < volume.voxel_count(); ++n)
            volume.set_value(static_cast<int>(n % 37), static_cast<int>(n / 37 % 5), static_cast<int>(n / 185), 100.0);
        const double lowest = type == ScalarType::int16 ? -32768.0 : 0.0;
        const double highest = type == ScalarType::uint8 ? 255.0 : type == ScalarType::uint16 ? 65535.0 : 32767.0;
        volume.set_value(13, 2, 1, lowest);
        volume.set_value(36, 4, 1, highest);
        const VolumeStatistics stats = volume.statistics();
        EXPECT_EQ(stats.min, lowest);
        EXPECT_EQ(stats.max, highest);
        EXPECT_EQ(stats.finite_count, volume.voxel_count());
        EXPECT_EQ(stats.nan_count + stats.inf_count, 0u);
    }
}

TEST(Volume, ScalarTypeNamesRoundTrip) {
    for (ScalarType type : {ScalarType::uint8, ScalarType::uint16, ScalarType::int16, ScalarType::float32})
        EXPECT_EQ(parse_scalar_type(to_string(type)), type);
    EXPECT_FALSE(parse_scalar_type("double").has_value());
}

}  // namespace
}  // namespace volren
