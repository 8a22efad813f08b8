#pragma once
// A volume cut into fixed-size bricks with ghost voxels, each brick read when a renderer first needs it and kept
// in a cache that stays within a memory budget: the layout that lets a volume larger than memory render, and the
// one the CPU raycaster, bricked GL rendering and distributed rendering share (docs/architecture.md, "Bricks").
//
// Brick (a, b, c) owns the voxels [B a, B a + B) x [B b, ...) x [B c, ...) for the brick size B, and stores the
// box around them widened by the ghost width: every voxel a sample marched in that brick can read. Ghost voxels
// past the volume's faces repeat the border voxel, exactly as the renderers' filters clamp today, so a brick's
// samples reconstruct the values the whole volume gives, bit for bit.

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include <volren/core/gradient.h>
#include <volren/core/render_settings.h>
#include <volren/core/render_stats.h>
#include <volren/core/volume.h>
#include <volren/core/volume_grid.h>
#include <volren/core/voxel_file.h>

namespace volren {

/// Voxels a brick stores beyond the ones it owns, before (towards index 0) and after them on every axis.
struct GhostWidth {
    int before = 0;
    int after = 0;
    bool operator==(const GhostWidth&) const = default;
};

/// The ghost width a renderer needs, derived from what one sample reads. A sample is read from the brick that
/// owns its lower corner voxel (the floor of its position, clamped as the filters clamp it), so:
///  - the reconstruction filter reads, from that corner, `behind` voxels before it and `reach` after it: nearest 0
///    and 1 (it rounds to the nearer corner), trilinear 0 and 1, the cubics 1 and 2 (filter_support);
///  - gradients (shading, 2D transfer functions) are computed per brick from its values and read at each of those
///    voxels, and each needs the values one voxel around it (every operator volren has is a 3x3x3 stencil:
///    gradient.h): 1 more each side.
/// So trilinear without gradients needs 0 before and 1 after; with gradients 1 and 2; the cubics 2 and 3.
GhostWidth ghost_width(Filter filter, bool gradients);
/// The voxels a filter reads before and after a sample's lower corner voxel (see ghost_width).
GhostWidth filter_support(Filter filter);

/// How a volume of `volume_dims` voxels is cut into bricks.
struct BrickLayout {
    /// Throws volren::Error unless brick_size is a power of two from 8 (the macrocell size, so that a macrocell
    /// lies in one brick) to 512, and the ghost widths are 0..brick_size.
    BrickLayout(glm::ivec3 volume_dims, int brick_size, GhostWidth ghost);

    glm::ivec3 volume_dims;
    int brick_size;
    GhostWidth ghost;
    glm::ivec3 brick_counts;  ///< bricks per axis: ceil(volume_dims / brick_size)

    /// Stored voxels per axis of every brick (the far bricks too: their ghosts repeat the border).
    int padded_size() const { return brick_size + ghost.before + ghost.after; }
    std::size_t padded_voxels() const {
        const auto n = static_cast<std::size_t>(padded_size());
        return n * n * n;
    }
    std::size_t brick_count() const {
        return static_cast<std::size_t>(brick_counts.x) * static_cast<std::size_t>(brick_counts.y) *
               static_cast<std::size_t>(brick_counts.z);
    }
    std::size_t brick_index(glm::ivec3 brick) const {
        return static_cast<std::size_t>(brick.x) +
               static_cast<std::size_t>(brick_counts.x) *
                   (static_cast<std::size_t>(brick.y) + static_cast<std::size_t>(brick_counts.y) * brick.z);
    }
    glm::ivec3 brick_at(std::size_t index) const;
    /// The first stored voxel of a brick (its owned origin less the ghost), which may lie outside the volume.
    glm::ivec3 stored_origin(glm::ivec3 brick) const { return brick * brick_size - ghost.before; }
};

/// A finite value range holding every finite stored voxel of a brick (ghosts included; the union of its
/// macrocells' ranges, which reach a little further): what any sample in it can reconstruct with a filter that
/// interpolates (nearest, trilinear); 0..0 when no voxel it covers is finite.
struct BrickRange {
    float min = 0.0f;
    float max = 0.0f;
    bool operator==(const BrickRange&) const = default;
};

/// What a renderer asks of its bricks: their size, the filter (which sets the ghosts and the macrocells' support)
/// and whether it reads gradients, computed with which operator.
struct BrickSpec {
    int brick_size = 32;
    Filter filter = Filter::trilinear;
    std::optional<GradientOperator> gradients;
};

class BrickedVolume {
public:
    /// Bricks copied out of a volume in memory.
    BrickedVolume(std::shared_ptr<const Volume> volume, const BrickSpec& spec, std::uint64_t cache_budget_bytes);
    /// Bricks read in place from a file (voxel_file.h), never holding the whole volume: the per-brick ranges and
    /// the statistics come from one pass over the mapping at construction, releasing its pages as it goes.
    BrickedVolume(std::shared_ptr<const MappedVoxelFile> file, const BrickSpec& spec, std::uint64_t cache_budget_bytes);
    ~BrickedVolume();

    const BrickLayout& layout() const { return layout_; }
    const BrickSpec& spec() const { return spec_; }
    /// The grid's dims and placement (the file's, or the volume's).
    const VolumeGrid& grid() const { return grid_; }
    glm::ivec3 dims() const { return layout_.volume_dims; }
    ScalarType type() const { return type_; }
    /// Bytes of one stored brick of values, and of one of gradients (a glm::vec3 per stored voxel).
    std::size_t brick_bytes() const { return layout_.padded_voxels() * scalar_size(type_); }
    std::size_t gradient_brick_bytes() const { return layout_.padded_voxels() * sizeof(glm::vec3); }
    std::uint64_t budget_bytes() const { return budget_bytes_; }
    /// The file the bricks are read from; null for bricks of a volume in memory.
    const std::shared_ptr<const MappedVoxelFile>& file() const { return file_; }
    /// Of the owned voxels, each counted once.
    const VolumeStatistics& statistics() const { return statistics_; }
    const BrickRange& range(glm::ivec3 brick) const { return ranges_[layout_.brick_index(brick)]; }
    /// The value range of macrocell (a, b, c) (macrocell_size^3 voxels, ray_sampling.h) over every voxel the
    /// filter can read from a sample in it, one voxel wider each side (as src/cpu/macrocells.h records it), in
    /// the macrocell grid's x-fastest order: what empty-space skipping needs, without the volume in memory.
    const std::vector<BrickRange>& macrocell_ranges() const { return macrocell_ranges_; }
    glm::ivec3 macrocell_counts() const { return macrocell_counts_; }

    /// A brick held resident while the Pin lives: its stored voxels, x fastest, native byte order, padded_size()
    /// per axis, the owned voxel (B a, B b, B c) at stored index (ghost.before, ghost.before, ghost.before).
    class Pin {
    public:
        Pin() = default;
        Pin(Pin&& other) noexcept;
        Pin& operator=(Pin&& other) noexcept;
        ~Pin();
        const std::byte* voxels() const { return voxels_; }
        template <class T>
        const T* data() const {
            return reinterpret_cast<const T*>(voxels_);
        }
        explicit operator bool() const { return voxels_ != nullptr; }

    private:
        friend class BrickedVolume;
        Pin(const BrickedVolume* owner, std::size_t index, const std::byte* voxels)
            : owner_(owner), index_(index), voxels_(voxels) {}
        const BrickedVolume* owner_ = nullptr;
        std::size_t index_ = 0;
        const std::byte* voxels_ = nullptr;
    };

    /// Makes the brick resident (reading it, and first evicting the least recently used unpinned bricks when the
    /// budget is full) and pins it. Thread-safe: one lock per call, none while the voxels are read; two threads
    /// asking for one brick read it once. Throws volren::Error when every resident brick is pinned and the budget
    /// holds no more (the budget is smaller than the bricks the render's threads hold at once), or when the file
    /// cannot be read (truncated since it was opened: the message names it and the offset).
    Pin pin(glm::ivec3 brick) const;
    /// The brick's gradients (spec().gradients' operator, world units), a glm::vec3 per stored voxel in the layout
    /// of pin()'s values, equal bit for bit to compute_gradients' over the whole volume at every voxel a filter
    /// reads from a sample in the brick (the outermost stored layer, which no filter reads, holds zeros). Computed
    /// from the brick's values when first asked and cached within the same budget. Requires spec().gradients.
    Pin pin_gradients(glm::ivec3 brick) const;
    /// What the cache did so far (RenderStats::bricks), with the brick size and budget.
    BrickCacheStats cache_stats() const;

private:
    struct Slot;
    BrickedVolume(const BrickSpec& spec, glm::ivec3 dims, ScalarType type, std::uint64_t cache_budget_bytes,
                  VolumeGrid grid);
    void check_budget() const;
    void measure();
    std::size_t slot_bytes(std::size_t slot) const;
    void read_slot(std::size_t slot, std::byte* out) const;
    void read_brick(std::size_t index, std::byte* out) const;
    void compute_gradient_brick(std::size_t index, std::byte* out) const;
    Pin pin_slot(std::size_t slot) const;
    void unpin(std::size_t slot) const;

    BrickSpec spec_;
    VolumeGrid grid_;
    std::shared_ptr<const Volume> volume_;
    std::shared_ptr<const MappedVoxelFile> file_;
    const std::byte* voxels_ = nullptr;  ///< voxel (0,0,0) of the source
    Endian order_ = Endian::little;
    ScalarType type_ = ScalarType::uint8;
    BrickLayout layout_;
    std::uint64_t budget_bytes_ = 0;
    VolumeStatistics statistics_;
    std::vector<BrickRange> ranges_;
    glm::ivec3 macrocell_counts_{0};
    std::vector<BrickRange> macrocell_ranges_;

    mutable std::mutex mutex_;
    mutable std::condition_variable loaded_;
    mutable std::vector<Slot> slots_;          ///< brick n's values at n, its gradients at brick_count() + n
    mutable std::list<std::size_t> unpinned_;  ///< resident bricks no Pin holds, least recently used first
    mutable std::uint64_t resident_bytes_ = 0;
    mutable BrickCacheStats stats_;
};

}  // namespace volren
