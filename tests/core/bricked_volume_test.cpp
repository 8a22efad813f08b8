// The bricked volume (bricked_volume.h) and the in-place file reading under it (voxel_file.h), each against an
// independent computation: stored voxels against the volume's own values at clamped indices, gradient bricks
// against compute_gradients over the whole volume (bit for bit), statistics against Volume::statistics,
// macrocell ranges against a brute-force scan of each cell's support, and the cache's budget and errors.

#include <volren/core/bricked_volume.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include <volren/core/error.h>
#include <volren/core/gradient.h>
#include <volren/core/ray_sampling.h>
#include <volren/core/volume_io.h>
#include <volren/core/voxel_file.h>

namespace fs = std::filesystem;
using namespace volren;

namespace {

fs::path scratch_directory() {
    const fs::path directory = fs::temp_directory_path() / ("volren_bricked_" + std::to_string(::getpid()));
    fs::create_directories(directory);
    return directory;
}

// Distinct, irregular values (a hash), so that a brick read from the wrong place cannot match.
std::shared_ptr<Volume> hashed_volume(glm::ivec3 dims, ScalarType type) {
    auto volume = std::make_shared<Volume>(dims, type, glm::dvec3(0.7, 1.1, 1.3), glm::dvec3(-3.0, 2.0, 5.0));
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                const std::uint32_t h = (static_cast<std::uint32_t>(i) * 73856093u) ^
                                        (static_cast<std::uint32_t>(j) * 19349663u) ^
                                        (static_cast<std::uint32_t>(k) * 83492791u);
                volume->set_value(i, j, k, static_cast<double>(h % 251u) + (type == ScalarType::float32 ? 0.25 : 0.0));
            }
    return volume;
}

template <class T>
T stored_value(const BrickedVolume::Pin& pin, const BrickLayout& layout, glm::ivec3 local) {
    const auto n = static_cast<std::size_t>(layout.padded_size());
    return pin.data<T>()[static_cast<std::size_t>(local.x) +
                         n * (static_cast<std::size_t>(local.y) + n * static_cast<std::size_t>(local.z))];
}

// Every stored voxel of every brick is the volume's voxel at the clamped index (the border replicated).
template <class T>
void expect_bricks_match(const BrickedVolume& bricks, const Volume& volume) {
    const BrickLayout& layout = bricks.layout();
    const int size = layout.padded_size();
    for (std::size_t index = 0; index < layout.brick_count(); ++index) {
        const glm::ivec3 brick = layout.brick_at(index);
        const auto pin = bricks.pin(brick);
        for (int k = 0; k < size; ++k)
            for (int j = 0; j < size; ++j)
                for (int i = 0; i < size; ++i) {
                    const glm::ivec3 v =
                        glm::clamp(layout.stored_origin(brick) + glm::ivec3(i, j, k), glm::ivec3(0), volume.dims() - 1);
                    ASSERT_EQ(stored_value<T>(pin, layout, {i, j, k}), volume.data<T>()[volume.index(v.x, v.y, v.z)])
                        << "brick " << brick.x << "," << brick.y << "," << brick.z << " voxel " << i << "," << j << ","
                        << k;
                }
    }
}

}  // namespace

TEST(BrickedVolume, GhostWidthsFollowFromTheFilterAndTheGradientStencil) {
    // Derivation in bricked_volume.h: filter support (behind, reach) plus one voxel each way for gradients.
    EXPECT_EQ(ghost_width(Filter::trilinear, false), (GhostWidth{0, 1}));
    EXPECT_EQ(ghost_width(Filter::nearest, false), (GhostWidth{0, 1}));
    EXPECT_EQ(ghost_width(Filter::trilinear, true), (GhostWidth{1, 2}));
    EXPECT_EQ(ghost_width(Filter::tricubic_bspline, false), (GhostWidth{1, 2}));
    EXPECT_EQ(ghost_width(Filter::catmull_rom, true), (GhostWidth{2, 3}));
}

TEST(BrickedVolume, BricksHoldTheVolumesVoxelsWithTheBorderReplicated) {
    // Dims that are not multiples of the brick size, and a 1-voxel axis.
    for (const glm::ivec3 dims : {glm::ivec3(37, 20, 9), glm::ivec3(16, 1, 17)}) {
        const auto volume = hashed_volume(dims, ScalarType::uint16);
        const BrickedVolume bricks(volume, BrickSpec{8, Filter::catmull_rom, GradientOperator::central}, 1u << 26);
        EXPECT_EQ(bricks.layout().brick_counts, (dims + 7) / 8);
        expect_bricks_match<std::uint16_t>(bricks, *volume);
    }
}

TEST(BrickedVolume, GradientBricksEqualTheWholeVolumesGradientsBitForBit) {
    const glm::ivec3 dims(21, 18, 11);
    auto volume = hashed_volume(dims, ScalarType::float32);
    volume->set_value(5, 5, 5, std::numeric_limits<double>::quiet_NaN());  // its neighbours' gradients are zero
    for (const GradientOperator op :
         {GradientOperator::central, GradientOperator::sobel, GradientOperator::zucker_hummel}) {
        const std::vector<glm::vec3> expected = compute_gradients(*volume, op);
        const BrickedVolume bricks(volume, BrickSpec{8, Filter::trilinear, op}, 1u << 26);
        const BrickLayout& layout = bricks.layout();
        const int size = layout.padded_size();
        for (std::size_t index = 0; index < layout.brick_count(); ++index) {
            const glm::ivec3 brick = layout.brick_at(index);
            const auto pin = bricks.pin_gradients(brick);
            // Every voxel a trilinear sample in the brick reads: the owned ones and one after (filter support),
            // inside the volume.
            for (int k = layout.ghost.before; k < size - 1; ++k)
                for (int j = layout.ghost.before; j < size - 1; ++j)
                    for (int i = layout.ghost.before; i < size - 1; ++i) {
                        const glm::ivec3 v = layout.stored_origin(brick) + glm::ivec3(i, j, k);
                        if (glm::any(glm::greaterThanEqual(v, dims))) continue;
                        const glm::vec3 got = stored_value<glm::vec3>(pin, layout, {i, j, k});
                        const glm::vec3 want = expected[volume->index(v.x, v.y, v.z)];
                        ASSERT_EQ(std::memcmp(&got, &want, sizeof got), 0)
                            << to_string(op) << " voxel " << v.x << "," << v.y << "," << v.z << ": " << got.x << " vs "
                            << want.x;
                    }
        }
    }
}

TEST(BrickedVolume, StatisticsAndMacrocellRangesMatchABruteForceScan) {
    const glm::ivec3 dims(30, 17, 12);
    auto volume = hashed_volume(dims, ScalarType::float32);
    volume->set_value(3, 4, 5, std::numeric_limits<double>::quiet_NaN());
    volume->set_value(29, 16, 11, std::numeric_limits<double>::infinity());
    // Trilinear: a cell's samples read voxels 8c .. 8c + 8, recorded one voxel wider: 8c - 1 .. 8c + 9. The
    // cubics read one more before and after: 8c - 2 .. 8c + 10.
    for (const auto& [filter, before, after] :
         {std::tuple{Filter::trilinear, 1, 9}, std::tuple{Filter::catmull_rom, 2, 10}}) {
        const BrickedVolume bricks(volume, BrickSpec{16, filter, std::nullopt}, 1u << 26);
        const VolumeStatistics want = volume->statistics();
        EXPECT_EQ(bricks.statistics().min, want.min);
        EXPECT_EQ(bricks.statistics().max, want.max);
        EXPECT_EQ(bricks.statistics().finite_count, want.finite_count);
        EXPECT_EQ(bricks.statistics().nan_count, 1u);
        EXPECT_EQ(bricks.statistics().inf_count, 1u);
        const glm::ivec3 cells = bricks.macrocell_counts();
        ASSERT_EQ(cells, (dims + macrocell_size - 1) / macrocell_size);
        for (int c = 0; c < cells.z; ++c)
            for (int b = 0; b < cells.y; ++b)
                for (int a = 0; a < cells.x; ++a) {
                    const glm::ivec3 cell(a, b, c);
                    const glm::ivec3 lo = glm::max(cell * 8 - before, glm::ivec3(0));
                    const glm::ivec3 hi = glm::min(cell * 8 + after, dims - 1);
                    float vmin = std::numeric_limits<float>::infinity(), vmax = -vmin;
                    for (int k = lo.z; k <= hi.z; ++k)
                        for (int j = lo.y; j <= hi.y; ++j)
                            for (int i = lo.x; i <= hi.x; ++i) {
                                const auto v = static_cast<float>(volume->value(i, j, k));
                                if (!std::isfinite(v)) continue;
                                vmin = std::min(vmin, v);
                                vmax = std::max(vmax, v);
                            }
                    const BrickRange& range =
                        bricks.macrocell_ranges()[static_cast<std::size_t>(a + cells.x * (b + cells.y * c))];
                    EXPECT_EQ(range.min, vmin);
                    EXPECT_EQ(range.max, vmax);
                }
        // Each brick's range holds every finite value it stores.
        const BrickLayout& layout = bricks.layout();
        for (std::size_t index = 0; index < layout.brick_count(); ++index) {
            const glm::ivec3 brick = layout.brick_at(index);
            const auto pin = bricks.pin(brick);
            const BrickRange& range = bricks.range(brick);
            for (std::size_t n = 0; n < layout.padded_voxels(); ++n) {
                const float v = pin.data<float>()[n];
                if (!std::isfinite(v)) continue;
                ASSERT_GE(v, range.min);
                ASSERT_LE(v, range.max);
            }
        }
    }
}

TEST(BrickedVolume, FileBricksEqualTheLoadedVolumesInEitherByteOrder) {
    const fs::path directory = scratch_directory();
    const glm::ivec3 dims(19, 13, 10);
    const auto volume = hashed_volume(dims, ScalarType::int16);
    save_nrrd(*volume, directory / "volume.nrrd");
    const auto layout = in_place_layout(directory / "volume.nrrd");
    ASSERT_TRUE(layout.has_value());
    EXPECT_EQ(layout->dims, dims);
    EXPECT_EQ(layout->spacing, volume->spacing());
    const auto file = std::make_shared<const MappedVoxelFile>(*layout);
    const BrickedVolume bricks(file, BrickSpec{8, Filter::trilinear, GradientOperator::central}, 1u << 26);
    expect_bricks_match<std::int16_t>(bricks, *volume);
    EXPECT_EQ(bricks.grid().origin(), volume->origin());

    // The same voxels big-endian in a headerless raw file.
    std::vector<std::byte> swapped(volume->bytes().begin(), volume->bytes().end());
    for (std::size_t n = 0; n + 1 < swapped.size(); n += 2)
        std::swap(swapped[n], swapped[n + 1]);
    {
        std::ofstream out(directory / "volume_be.raw", std::ios::binary);
        out.write("HEADER", 6);
        out.write(reinterpret_cast<const char*>(swapped.data()), static_cast<std::streamsize>(swapped.size()));
    }
    RawVolumeDescription raw;
    raw.path = directory / "volume_be.raw";
    raw.dims = dims;
    raw.type = ScalarType::int16;
    raw.endian = Endian::big;
    raw.offset = 6;
    const BrickedVolume raw_bricks(std::make_shared<const MappedVoxelFile>(in_place_layout(raw)),
                                   BrickSpec{8, Filter::trilinear, std::nullopt}, 1u << 26);
    expect_bricks_match<std::int16_t>(raw_bricks, *volume);
    // The opening pass read the swapped bytes as the values they are.
    EXPECT_EQ(raw_bricks.statistics().min, volume->statistics().min);
    EXPECT_EQ(raw_bricks.statistics().max, volume->statistics().max);
    EXPECT_EQ(raw_bricks.macrocell_ranges(), bricks.macrocell_ranges());
    fs::remove_all(directory);
}

TEST(BrickedVolume, CompressedFilesHaveNoInPlaceLayout) {
    const fs::path directory = scratch_directory();
    {
        std::ofstream out(directory / "gzip.nrrd", std::ios::binary);
        out << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n";
    }
    EXPECT_FALSE(in_place_layout(directory / "gzip.nrrd").has_value());
    fs::remove_all(directory);
}

TEST(BrickedVolume, TheCacheStaysWithinItsBudgetAndSaysWhenItCannot) {
    const glm::ivec3 dims(40, 40, 40);
    const auto volume = hashed_volume(dims, ScalarType::uint8);
    const BrickSpec spec{8, Filter::trilinear, std::nullopt};
    const std::size_t brick = 9 * 9 * 9;  // 8 + 0 + 1 per axis, one byte each
    const BrickedVolume bricks(volume, spec, 3 * brick);
    EXPECT_EQ(bricks.brick_bytes(), brick);
    // Every brick, twice over: far more than three fit, so bricks are evicted and read again.
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t index = 0; index < bricks.layout().brick_count(); ++index)
            EXPECT_TRUE(bricks.pin(bricks.layout().brick_at(index)));
    const BrickCacheStats stats = bricks.cache_stats();
    EXPECT_LE(stats.peak_resident_bytes, 3 * brick);
    EXPECT_EQ(stats.loads, 2 * bricks.layout().brick_count());
    EXPECT_EQ(stats.evictions, stats.loads - 3);
    // Three pinned at once fill the budget: a fourth is an error naming the budget, not a hang.
    const auto a = bricks.pin({0, 0, 0}), b = bricks.pin({1, 0, 0}), c = bricks.pin({2, 0, 0});
    try {
        (void)bricks.pin({3, 0, 0});
        ADD_FAILURE() << "a fourth pinned brick fitted a budget of three";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("memory budget of 2.1 KiB"), std::string::npos) << error.what();
    }
    // A budget smaller than one brick is refused up front.
    try {
        const BrickedVolume too_small(volume, spec, brick - 1);
        ADD_FAILURE() << "a budget below one brick was accepted";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("cannot hold a brick of 8^3 voxels"), std::string::npos)
            << error.what();
    }
    EXPECT_THROW(BrickedVolume(volume, BrickSpec{12, Filter::trilinear, std::nullopt}, 1u << 20), Error);
}

TEST(BrickedVolume, AFileTruncatedAfterItWasOpenedFailsNamingItAndTheOffset) {
    const fs::path directory = scratch_directory();
    const auto volume = hashed_volume({32, 32, 32}, ScalarType::uint8);
    save_nrrd(*volume, directory / "volume.nrrd");
    const auto file = std::make_shared<const MappedVoxelFile>(*in_place_layout(directory / "volume.nrrd"));
    const BrickedVolume bricks(file, BrickSpec{8, Filter::trilinear, std::nullopt}, 1u << 20);
    // Cut the file in the middle of the last brick layer: its bricks are read only now.
    fs::resize_file(directory / "volume.nrrd", fs::file_size(directory / "volume.nrrd") - 32 * 32 * 4);
    EXPECT_TRUE(bricks.pin({0, 0, 0}));
    try {
        (void)bricks.pin({0, 0, 3});
        ADD_FAILURE() << "a truncated brick was read";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find("volume.nrrd: truncated: the voxels at bytes"), std::string::npos) << message;
        EXPECT_NE(message.find("past the file's end at byte"), std::string::npos) << message;
    }
    fs::remove_all(directory);
}

TEST(BrickedVolume, BoxesOutsideTheGridRepeatTheNearestBorderVoxel) {
    const auto volume = hashed_volume({4, 3, 2}, ScalarType::uint8);
    std::vector<std::byte> box(3 * 2 * 2);
    // Entirely left of, below and in front of the grid: every voxel is (0, 0, 0)'s.
    copy_voxel_box(volume->bytes().data(), volume->dims(), ScalarType::uint8, Endian::little, {-5, -4, -3}, {3, 2, 2},
                   box);
    for (std::byte b : box)
        EXPECT_EQ(static_cast<std::uint8_t>(b), volume->data<std::uint8_t>()[0]);
    // Entirely right of the grid: row (j, k)'s last voxel.
    copy_voxel_box(volume->bytes().data(), volume->dims(), ScalarType::uint8, Endian::little, {6, 0, 0}, {3, 2, 2},
                   box);
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 3; ++i)
                EXPECT_EQ(static_cast<std::uint8_t>(box[static_cast<std::size_t>(i + 3 * (j + 2 * k))]),
                          volume->data<std::uint8_t>()[volume->index(3, j, k)]);
}
