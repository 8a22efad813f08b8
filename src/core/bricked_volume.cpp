// Bricks with ghost voxels and the least-recently-used brick cache behind them (bricked_volume.h).

#include <volren/core/bricked_volume.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <type_traits>
#include <utility>
#include <cmath>
#include <limits>
#include <new>
#include <span>
#include <string>

#include <volren/core/error.h>

#include <sys/mman.h>

#include <volren/core/ray_sampling.h>

#include "io_common.h"
#include "parallel.h"

namespace volren {

GhostWidth filter_support(Filter filter) {
    const bool cubic = filter == Filter::tricubic_bspline || filter == Filter::catmull_rom;
    return {cubic ? 1 : 0, cubic ? 2 : 1};
}

GhostWidth ghost_width(Filter filter, bool gradients) {
    const GhostWidth support = filter_support(filter);
    const int stencil = gradients ? 1 : 0;  // 3x3x3 gradient operators
    return {support.before + stencil, support.after + stencil};
}

BrickLayout::BrickLayout(glm::ivec3 dims, int size, GhostWidth ghost_width)
    : volume_dims(dims), brick_size(size), ghost(ghost_width) {
    if (size < 8 || size > 512 || !std::has_single_bit(static_cast<unsigned>(size)))
        throw Error("brick size must be a power of two from 8 to 512, got " + std::to_string(size));
    if (ghost.before < 0 || ghost.after < 0 || ghost.before > size || ghost.after > size)
        throw Error("ghost widths must lie in 0.." + std::to_string(size) + ", got " + std::to_string(ghost.before) +
                    " and " + std::to_string(ghost.after));
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) throw Error("bricked volume dims must be positive");
    brick_counts = (dims + size - 1) / size;
}

glm::ivec3 BrickLayout::brick_at(std::size_t index) const {
    const auto nx = static_cast<std::size_t>(brick_counts.x), ny = static_cast<std::size_t>(brick_counts.y);
    return {static_cast<int>(index % nx), static_cast<int>(index / nx % ny), static_cast<int>(index / (nx * ny))};
}

namespace {

// A brick's storage, mapped anonymously page by page rather than taken from the heap: an evicted brick's pages go
// back to the system at once, so the process's resident memory follows the cache's bytes. (From malloc, bricks of
// tens to hundreds of KiB land in the heap once glibc raises its mmap threshold, and freed ones fragment it: a
// 512 MiB cache measured 741 MiB resident.)
struct UnmapBrick {
    std::size_t bytes = 0;
    void operator()(std::byte* storage) const { ::munmap(storage, bytes); }
};
using BrickStorage = std::unique_ptr<std::byte[], UnmapBrick>;

BrickStorage allocate_brick(std::size_t bytes) {
    void* storage = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (storage == MAP_FAILED) throw std::bad_alloc();
    return BrickStorage(static_cast<std::byte*>(storage), UnmapBrick{bytes});
}

}  // namespace

struct BrickedVolume::Slot {
    BrickStorage voxels;
    int pins = 0;
    bool loading = false;
    bool listed = false;  // in unpinned_
    std::list<std::size_t>::iterator position;
};

namespace {
VolumeGrid grid_of(const VoxelFileLayout& layout) {
    VolumeGrid grid(layout.dims, layout.spacing, layout.origin);
    grid.set_direction(layout.direction);
    return grid;
}
}  // namespace

BrickedVolume::BrickedVolume(const BrickSpec& spec, glm::ivec3 dims, ScalarType type, std::uint64_t cache_budget_bytes,
                             VolumeGrid grid)
    : spec_(spec),
      grid_(std::move(grid)),
      type_(type),
      layout_(dims, spec.brick_size, ghost_width(spec.filter, spec.gradients.has_value())),
      budget_bytes_(cache_budget_bytes) {}

BrickedVolume::BrickedVolume(std::shared_ptr<const Volume> volume, const BrickSpec& spec,
                             std::uint64_t cache_budget_bytes)
    : BrickedVolume(spec, volume->dims(), volume->type(), cache_budget_bytes, volume->grid()) {
    volume_ = std::move(volume);
    voxels_ = volume_->bytes().data();
    order_ = std::endian::native == std::endian::little ? Endian::little : Endian::big;
    check_budget();
    measure();
}

BrickedVolume::BrickedVolume(std::shared_ptr<const MappedVoxelFile> file, const BrickSpec& spec,
                             std::uint64_t cache_budget_bytes)
    : BrickedVolume(spec, file->layout().dims, file->layout().type, cache_budget_bytes, grid_of(file->layout())) {
    file_ = std::move(file);
    voxels_ = file_->voxels();
    order_ = file_->layout().endian;
    check_budget();
    measure();
}

BrickedVolume::~BrickedVolume() = default;

void BrickedVolume::check_budget() const {
    if (budget_bytes_ < brick_bytes()) {
        const std::string what = "a brick of " + std::to_string(layout_.brick_size) + "^3 voxels with ghosts (" +
                                 std::to_string(layout_.padded_size()) + "^3 " + std::string(to_string(type_)) + ", " +
                                 io::format_bytes(brick_bytes()) + ")";
        throw Error("memory budget of " + io::format_bytes(budget_bytes_) + " cannot hold " + what);
    }
    slots_.resize(2 * layout_.brick_count());
    stats_.brick_size = layout_.brick_size;
    stats_.budget_bytes = budget_bytes_;
}

namespace {

// A value range being gathered; empty (min > max) until a finite value is added.
struct Range {
    float min = std::numeric_limits<float>::infinity();
    float max = -std::numeric_limits<float>::infinity();
    void add(const Range& other) {
        min = std::min(min, other.min);
        max = std::max(max, other.max);
    }
    BrickRange finished() const { return min <= max ? BrickRange{min, max} : BrickRange{}; }
};

// The finite range of values[first, end) as the renderers read them (as float: exact for every type).
template <class T>
Range row_range(const T* values, int first, int end) {
    if constexpr (std::is_integral_v<T>) {
        if (first >= end) return {};
        T lo = values[first], hi = values[first];
        for (int i = first + 1; i < end; ++i) {
            lo = std::min(lo, values[i]);
            hi = std::max(hi, values[i]);
        }
        return {static_cast<float>(lo), static_cast<float>(hi)};
    } else {
        Range range;
        for (int i = first; i < end; ++i)
            if (std::isfinite(values[i])) {  // a sample touching a NaN or Inf voxel is transparent: no range
                range.min = std::min(range.min, values[i]);
                range.max = std::max(range.max, values[i]);
            }
        return range;
    }
}

// Adds a row of owned voxels to the statistics (each voxel is owned by one layer, so it is counted once).
template <class T>
void add_to_statistics(const T* values, int count, VolumeStatistics& statistics) {
    const Range range = row_range(values, 0, count);
    std::uint64_t finite = static_cast<std::uint64_t>(count);
    if constexpr (std::is_floating_point_v<T>) {
        for (int i = 0; i < count; ++i)
            if (!std::isfinite(values[i])) {
                --finite;
                ++(std::isnan(values[i]) ? statistics.nan_count : statistics.inf_count);
            }
    }
    if (finite == 0) return;
    statistics.min = statistics.finite_count ? std::min(statistics.min, static_cast<double>(range.min)) : range.min;
    statistics.max = statistics.finite_count ? std::max(statistics.max, static_cast<double>(range.max)) : range.max;
    statistics.finite_count += finite;
}

void add_statistics(VolumeStatistics& total, const VolumeStatistics& part) {
    if (part.finite_count) {
        total.min = total.finite_count ? std::min(total.min, part.min) : part.min;
        total.max = total.finite_count ? std::max(total.max, part.max) : part.max;
    }
    total.finite_count += part.finite_count;
    total.nan_count += part.nan_count;
    total.inf_count += part.inf_count;
}

// One layer of bricks' macrocells (cells [first_cell_z, end_cell_z) along z, into layer_cells from the layer's
// first) and the statistics of its owned slices
// [owned_first, owned_end), straight from the source in one pass over the slices they need. A cell's range is the
// finite range over its support box [8c - before, 8c - before + box) clamped into the grid; the box is separable,
// so it is gathered along x per row, then along y per slice, then along z: each voxel is read about box / 8 times
// (1.4 for trilinear) instead of (box / 8)^3.
template <class T>
void measure_layer(const std::byte* voxels, glm::ivec3 dims, bool swap, int before, int box, glm::ivec3 cells,
                   int first_cell_z, int end_cell_z, int owned_first, int owned_end, std::vector<Range>& layer_cells,
                   VolumeStatistics& statistics) {
    const int first_slice = std::max(first_cell_z * macrocell_size - before, 0);
    const int end_slice = std::min((end_cell_z - 1) * macrocell_size - before + box, dims.z);
    const int slices = end_slice - first_slice;
    const auto plane_cells = static_cast<std::size_t>(cells.x) * static_cast<std::size_t>(cells.y);
    std::vector<Range> planes(static_cast<std::size_t>(slices) * plane_cells);  // per slice: gathered along x, y
    std::vector<VolumeStatistics> slice_statistics(static_cast<std::size_t>(slices));
    auto window = [&](int cell, int size) {
        return std::pair{std::max(cell * macrocell_size - before, 0),
                         std::min(cell * macrocell_size - before + box, size)};
    };
    detail::parallel_for(0, slices, 1, [&](int first, int end) {
        std::vector<T> row(static_cast<std::size_t>(dims.x));
        std::vector<Range> rows(static_cast<std::size_t>(dims.y) * static_cast<std::size_t>(cells.x));
        for (int s = first; s != end; ++s) {
            const int k = first_slice + s;
            for (int j = 0; j < dims.y; ++j) {
                // The row in native order: a copy (swapped for a file in the other byte order) that the loops
                // below read as a plain array.
                const std::byte* source =
                    voxels + (static_cast<std::size_t>(dims.x) *
                              (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims.y) * k)) *
                                 sizeof(T);
                std::memcpy(row.data(), source, row.size() * sizeof(T));
                if (swap) io::swap_bytes({reinterpret_cast<std::byte*>(row.data()), row.size() * sizeof(T)}, sizeof(T));
                if (k >= owned_first && k < owned_end)
                    add_to_statistics(row.data(), dims.x, slice_statistics[static_cast<std::size_t>(s)]);
                for (int a = 0; a < cells.x; ++a) {
                    const auto [x0, x1] = window(a, dims.x);
                    rows[static_cast<std::size_t>(j) * cells.x + a] = row_range(row.data(), x0, x1);
                }
            }
            Range* plane = &planes[static_cast<std::size_t>(s) * plane_cells];
            for (int b = 0; b < cells.y; ++b) {
                const auto [y0, y1] = window(b, dims.y);
                for (int a = 0; a < cells.x; ++a) {
                    Range range;
                    for (int j = y0; j < y1; ++j)
                        range.add(rows[static_cast<std::size_t>(j) * cells.x + a]);
                    plane[static_cast<std::size_t>(b) * cells.x + a] = range;
                }
            }
        }
    });
    for (const VolumeStatistics& part : slice_statistics)
        add_statistics(statistics, part);
    detail::parallel_for(first_cell_z, end_cell_z, 1, [&](int first, int end) {
        for (int c = first; c != end; ++c) {
            const auto [z0, z1] = window(c, dims.z);
            for (std::size_t n = 0; n < plane_cells; ++n) {
                Range range;
                for (int k = z0; k < z1; ++k)
                    range.add(planes[static_cast<std::size_t>(k - first_slice) * plane_cells + n]);
                layer_cells[static_cast<std::size_t>(c - first_cell_z) * plane_cells + n] = range;
            }
        }
    });
}

}  // namespace

void BrickedVolume::measure() {
    const bool swap = (order_ == Endian::little) != (std::endian::native == std::endian::little);
    const glm::ivec3 counts = layout_.brick_counts;
    const int cells_per_brick = layout_.brick_size / macrocell_size;
    macrocell_counts_ = (dims() + macrocell_size - 1) / macrocell_size;
    macrocell_ranges_.assign(static_cast<std::size_t>(macrocell_counts_.x) * macrocell_counts_.y * macrocell_counts_.z,
                             BrickRange{});
    // A macrocell records every voxel a filter reads from a sample in it, and one more each side (as
    // src/cpu/macrocells.h does, so that the skipping decisions are the same as on a volume in memory).
    const GhostWidth support = filter_support(spec_.filter);
    const int before = support.before + 1;
    const int box = macrocell_size + support.before + support.after + 2;
    // One layer of bricks (a z range of slices) at a time; a mapped file's pages are released after each, so the
    // pass never holds more than a layer's slices.
    const auto plane_cells =
        static_cast<std::size_t>(macrocell_counts_.x) * static_cast<std::size_t>(macrocell_counts_.y);
    std::vector<Range> layer_cells(static_cast<std::size_t>(cells_per_brick) * plane_cells);
    ranges_.assign(layout_.brick_count(), BrickRange{});
    for (int c = 0; c < counts.z; ++c) {
        const int first_cell = c * cells_per_brick;
        const int end_cell = std::min(first_cell + cells_per_brick, macrocell_counts_.z);
        const int owned_first = c * layout_.brick_size;
        const int owned_end = std::min(owned_first + layout_.brick_size, dims().z);
        auto layer = [&](auto zero) {
            measure_layer<decltype(zero)>(voxels_, dims(), swap, before, box, macrocell_counts_, first_cell, end_cell,
                                          owned_first, owned_end, layer_cells, statistics_);
        };
        switch (type_) {
        case ScalarType::uint8: layer(std::uint8_t{}); break;
        case ScalarType::uint16: layer(std::uint16_t{}); break;
        case ScalarType::int16: layer(std::int16_t{}); break;
        case ScalarType::float32: layer(float{}); break;
        }
        if (file_) file_->release_pages();
        for (int cz = first_cell; cz < end_cell; ++cz)
            for (std::size_t n = 0; n < plane_cells; ++n)
                macrocell_ranges_[static_cast<std::size_t>(cz) * plane_cells + n] =
                    layer_cells[static_cast<std::size_t>(cz - first_cell) * plane_cells + n].finished();
        // A brick's range: the union of its macrocells', whose supports cover its stored box (a cell's support
        // reaches a voxel further each way than the filter, the brick's ghosts at most the gradient stencil's).
        for (int by = 0; by < counts.y; ++by)
            for (int bx = 0; bx < counts.x; ++bx) {
                const glm::ivec3 first(bx * cells_per_brick, by * cells_per_brick, first_cell);
                const glm::ivec3 end = glm::min(first + cells_per_brick, macrocell_counts_);
                Range range;
                for (int cz = first.z; cz < end.z; ++cz)
                    for (int cy = first.y; cy < end.y; ++cy)
                        for (int cx = first.x; cx < end.x; ++cx)
                            range.add(layer_cells[static_cast<std::size_t>(cz - first_cell) * plane_cells +
                                                  static_cast<std::size_t>(cy) * macrocell_counts_.x + cx]);
                ranges_[layout_.brick_index({bx, by, c})] = range.finished();
            }
    }
}

void BrickedVolume::read_brick(std::size_t index, std::byte* out) const {
    const glm::ivec3 brick = layout_.brick_at(index);
    const glm::ivec3 first = layout_.stored_origin(brick);
    const int size = layout_.padded_size();
    if (file_) {
        // The bytes the box spans in the file: a file truncated since it was opened is an error, not a SIGBUS.
        const std::size_t element = scalar_size(type_);
        const glm::ivec3 lo = glm::max(first, glm::ivec3(0)), hi = glm::min(first + size, dims()) - 1;
        auto offset = [&](glm::ivec3 v) {
            return file_->layout().data_offset +
                   (static_cast<std::uint64_t>(v.x) +
                    static_cast<std::uint64_t>(dims().x) *
                        (static_cast<std::uint64_t>(v.y) + static_cast<std::uint64_t>(dims().y) * v.z)) *
                       element;
        };
        file_->check_holds(offset(lo), offset(hi) + element);
    }
    copy_voxel_box(voxels_, dims(), type_, order_, first, glm::ivec3(size), {out, brick_bytes()});
    if (file_) file_->release_pages();
}

std::size_t BrickedVolume::slot_bytes(std::size_t slot) const {
    return slot < layout_.brick_count() ? brick_bytes() : gradient_brick_bytes();
}

void BrickedVolume::read_slot(std::size_t slot, std::byte* out) const {
    if (slot < layout_.brick_count()) read_brick(slot, out);
    else compute_gradient_brick(slot - layout_.brick_count(), out);
}

void BrickedVolume::compute_gradient_brick(std::size_t index, std::byte* out) const {
    const glm::ivec3 brick = layout_.brick_at(index);
    const Pin values = pin_slot(index);
    // The stored values as float, the type compute_gradients differences in.
    const std::size_t count = layout_.padded_voxels();
    std::vector<float> box(count);
    switch (type_) {
    case ScalarType::uint8: std::copy_n(values.data<std::uint8_t>(), count, box.begin()); break;
    case ScalarType::uint16: std::copy_n(values.data<std::uint16_t>(), count, box.begin()); break;
    case ScalarType::int16: std::copy_n(values.data<std::int16_t>(), count, box.begin()); break;
    case ScalarType::float32: std::copy_n(values.data<float>(), count, box.begin()); break;
    }
    // Gradients at the stored voxels inside the volume, less the outermost layer (whose stencils would leave the
    // box; no filter reads it: ghost_width).
    const int size = layout_.padded_size();
    const glm::ivec3 stored = layout_.stored_origin(brick);
    const glm::ivec3 first = glm::max(stored + 1, glm::ivec3(0));
    const glm::ivec3 end = glm::min(stored + size - 1, dims());
    auto* gradients = reinterpret_cast<glm::vec3*>(out);
    std::fill_n(gradients, count, glm::vec3(0.0f));
    if (!(first.x < end.x && first.y < end.y && first.z < end.z)) return;
    // Row by row, straight into the brick's layout.
    const glm::ivec3 inner = end - first;
    for (int k = 0; k < inner.z; ++k)
        for (int j = 0; j < inner.y; ++j) {
            const glm::ivec3 row = first + glm::ivec3(0, j, k);
            const glm::ivec3 local = row - stored;
            compute_gradient_box(
                box.data(), stored, glm::ivec3(size), dims(), grid_.spacing(), *spec_.gradients, row, {inner.x, 1, 1},
                gradients + static_cast<std::size_t>(local.x) +
                    static_cast<std::size_t>(size) *
                        (static_cast<std::size_t>(local.y) + static_cast<std::size_t>(size) * local.z));
        }
}

BrickedVolume::Pin BrickedVolume::pin(glm::ivec3 brick) const {
    return pin_slot(layout_.brick_index(brick));
}

BrickedVolume::Pin BrickedVolume::pin_gradients(glm::ivec3 brick) const {
    if (!spec_.gradients) throw Error("bricked volume: gradients were not asked for (BrickSpec::gradients)");
    return pin_slot(layout_.brick_count() + layout_.brick_index(brick));
}

BrickedVolume::Pin BrickedVolume::pin_slot(std::size_t index) const {
    std::unique_lock lock(mutex_);
    Slot& slot = slots_[index];
    while (slot.loading)
        loaded_.wait(lock);
    if (slot.voxels) {
        if (slot.pins++ == 0 && slot.listed) {
            unpinned_.erase(slot.position);
            slot.listed = false;
        }
        ++stats_.hits;
        return Pin(this, index, slot.voxels.get());
    }
    const std::uint64_t bytes = slot_bytes(index);
    while (resident_bytes_ + bytes > budget_bytes_) {
        if (unpinned_.empty())
            throw Error("memory budget of " + io::format_bytes(budget_bytes_) +
                        " is full of bricks in use by the "
                        "render at once (bricks of " +
                        io::format_bytes(brick_bytes()) +
                        (spec_.gradients ? " and gradient bricks of " + io::format_bytes(gradient_brick_bytes()) : "") +
                        "): raise --max-memory or use fewer --threads");
        const std::size_t evicted = unpinned_.front();
        Slot& victim = slots_[evicted];
        unpinned_.pop_front();
        victim.listed = false;
        victim.voxels.reset();
        resident_bytes_ -= slot_bytes(evicted);
        ++stats_.evictions;
    }
    slot.loading = true;
    resident_bytes_ += bytes;
    stats_.peak_resident_bytes = std::max(stats_.peak_resident_bytes, resident_bytes_);
    lock.unlock();
    BrickStorage voxels;
    try {
        voxels = allocate_brick(bytes);  // page-aligned, for the float and vec3 reads
        read_slot(index, voxels.get());
    } catch (...) {
        lock.lock();
        slot.loading = false;
        resident_bytes_ -= bytes;
        loaded_.notify_all();
        throw;
    }
    lock.lock();
    slot.voxels = std::move(voxels);
    slot.loading = false;
    slot.pins = 1;
    ++stats_.loads;
    loaded_.notify_all();
    return Pin(this, index, slot.voxels.get());
}

void BrickedVolume::unpin(std::size_t index) const {
    std::lock_guard lock(mutex_);
    Slot& slot = slots_[index];
    if (--slot.pins == 0) {
        slot.position = unpinned_.insert(unpinned_.end(), index);
        slot.listed = true;
    }
}

BrickCacheStats BrickedVolume::cache_stats() const {
    std::lock_guard lock(mutex_);
    return stats_;
}

BrickedVolume::Pin::Pin(Pin&& other) noexcept
    : owner_(std::exchange(other.owner_, nullptr)),
      index_(other.index_),
      voxels_(std::exchange(other.voxels_, nullptr)) {}

BrickedVolume::Pin& BrickedVolume::Pin::operator=(Pin&& other) noexcept {
    if (this != &other) {
        if (owner_) owner_->unpin(index_);
        owner_ = std::exchange(other.owner_, nullptr);
        index_ = other.index_;
        voxels_ = std::exchange(other.voxels_, nullptr);
    }
    return *this;
}

BrickedVolume::Pin::~Pin() {
    if (owner_) owner_->unpin(index_);
}

}  // namespace volren
