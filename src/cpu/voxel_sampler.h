#pragma once
// Internal: where the kernels read voxels from. A sampler locates a sample's footprint and reconstructs the value
// and gradient over it, from a volume in memory (FlatSampler) or from a bricked volume read in place
// (BrickSampler, bricked_volume.h). Both give the same footprint weights and read the same voxels, so an image is
// bit-identical whichever the volume came through.

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>

#include <glm/vec3.hpp>

#include <volren/core/bricked_volume.h>

#include "reconstruction.h"

namespace volren::cpu {

/// A volume in memory: the voxels (and gradients) as arrays over the whole grid.
template <class Voxel>
struct FlatSampler {
    using voxel_type = Voxel;
    static constexpr bool bricked = false;
    const Voxel* voxels;
    const glm::vec3* gradients;  ///< null when the plan has no gradients
    const SampleGrid* grid;
    const CubicKernel* cubic;

    template <FilterKind filter>
    [[gnu::always_inline]] Footprint<filter> locate(const glm::vec3& p) const {
        return cpu::locate<filter>(*grid, p, cubic);
    }
    template <FilterKind filter>
    [[gnu::always_inline]] float value(const Footprint<filter>& footprint) const {
        return reconstruct<float, filter>(voxels, *grid, footprint);
    }
    template <FilterKind filter>
    [[gnu::always_inline]] glm::vec3 gradient(const Footprint<filter>& footprint) const {
        return reconstruct<glm::vec3, filter>(gradients, *grid, footprint);
    }
};

/// A bricked volume: each sample is read from the brick that owns its lower corner voxel (its position floored and
/// clamped as locate clamps it), whose ghosts hold every other voxel the filter reads (ghost_width). The sampler
/// keeps the last few bricks it read pinned (`capacity` of them, at most max_pinned), so that the rays of a tile,
/// which cross the same bricks one after another, pin each once per tile rather than once per ray; a sample only
/// compares its brick with the current one. It holds pins: one sampler per tile (copies start with none), never
/// shared between threads.
template <class Voxel>
class BrickSampler {
public:
    using voxel_type = Voxel;
    static constexpr bool bricked = true;
    static constexpr int max_pinned = 16;

    BrickSampler(const BrickedVolume& bricks, glm::ivec3 dims, const CubicKernel* cubic, bool gradients, int capacity)
        : bricks_(&bricks),
          grid_(dims, bricks.layout().padded_size()),
          cubic_(cubic),
          gradients_(gradients),
          shift_(std::countr_zero(static_cast<unsigned>(bricks.layout().brick_size))),
          capacity_(std::clamp(capacity, 1, max_pinned)) {}
    BrickSampler(const BrickSampler& other)
        : bricks_(other.bricks_),
          grid_(other.grid_),
          cubic_(other.cubic_),
          gradients_(other.gradients_),
          shift_(other.shift_),
          capacity_(other.capacity_) {}
    BrickSampler& operator=(const BrickSampler&) = delete;

    template <FilterKind filter>
    [[gnu::always_inline]] Footprint<filter> locate(const glm::vec3& p) const {
        const glm::ivec3 lower =
            glm::min(glm::ivec3(glm::clamp(p, glm::vec3(0.0f), grid_.max_position)), grid_.max_base);
        const glm::ivec3 brick(lower.x >> shift_, lower.y >> shift_, lower.z >> shift_);
        if (brick != current_) [[unlikely]]
            enter(brick);
        return cpu::locate<filter>(grid_, p, cubic_, origin_);
    }
    template <FilterKind filter>
    [[gnu::always_inline]] float value(const Footprint<filter>& footprint) const {
        return reconstruct<float, filter>(voxels_, grid_, footprint);
    }
    template <FilterKind filter>
    [[gnu::always_inline]] glm::vec3 gradient(const Footprint<filter>& footprint) const {
        return reconstruct<glm::vec3, filter>(gradient_voxels_, grid_, footprint);
    }

private:
    struct Entry {
        glm::ivec3 brick{-1};
        std::uint64_t used = 0;
        BrickedVolume::Pin values;
        BrickedVolume::Pin gradients;
    };

    [[gnu::noinline]] void enter(const glm::ivec3& brick) const {
        Entry* entry = nullptr;
        for (int n = 0; n < pinned_ && !entry; ++n)
            if (entries_[n].brick == brick) entry = &entries_[n];
        if (!entry) {
            if (pinned_ < capacity_) {
                entry = &entries_[pinned_++];
            } else {
                // The least recently entered brick is let go first, so the tile never holds more than capacity.
                entry = &entries_[0];
                for (int n = 1; n < pinned_; ++n)
                    if (entries_[n].used < entry->used) entry = &entries_[n];
                entry->values = {};
                entry->gradients = {};
            }
            entry->values = bricks_->pin(brick);
            if (gradients_) entry->gradients = bricks_->pin_gradients(brick);
            entry->brick = brick;
        }
        entry->used = ++clock_;
        voxels_ = entry->values.template data<Voxel>();
        gradient_voxels_ = gradients_ ? entry->gradients.template data<glm::vec3>() : nullptr;
        origin_ = bricks_->layout().stored_origin(brick);
        current_ = brick;
    }

    const BrickedVolume* bricks_;
    SampleGrid grid_;  ///< the volume's dims, the brick's strides
    const CubicKernel* cubic_;
    bool gradients_;
    int shift_;  ///< log2 of the brick size
    int capacity_;
    mutable std::array<Entry, max_pinned> entries_;
    mutable int pinned_ = 0;
    mutable std::uint64_t clock_ = 0;
    mutable glm::ivec3 current_{-1};
    mutable glm::ivec3 origin_{0};
    mutable const Voxel* voxels_ = nullptr;
    mutable const glm::vec3* gradient_voxels_ = nullptr;
};

}  // namespace volren::cpu
