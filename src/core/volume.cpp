#include <volren/core/volume.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <volren/core/error.h>

namespace volren {

std::size_t scalar_size(ScalarType type) {
    switch (type) {
    case ScalarType::uint8: return 1;
    case ScalarType::uint16: return 2;
    case ScalarType::int16: return 2;
    case ScalarType::float32: return 4;
    }
    return 0;
}

std::string_view to_string(ScalarType type) {
    switch (type) {
    case ScalarType::uint8: return "uint8";
    case ScalarType::uint16: return "uint16";
    case ScalarType::int16: return "int16";
    case ScalarType::float32: return "float32";
    }
    return "unknown";
}

std::optional<ScalarType> parse_scalar_type(std::string_view name) {
    for (ScalarType type : {ScalarType::uint8, ScalarType::uint16, ScalarType::int16, ScalarType::float32})
        if (name == to_string(type)) return type;
    return std::nullopt;
}

std::optional<std::uint64_t> volume_size_bytes(glm::ivec3 dims, ScalarType type) {
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) return std::nullopt;
    std::uint64_t total = scalar_size(type);
    for (int axis = 0; axis < 3; ++axis) {
        const auto n = static_cast<std::uint64_t>(dims[axis]);
        if (total > std::numeric_limits<std::uint64_t>::max() / n) return std::nullopt;
        total *= n;
    }
    return total;
}

namespace {
std::string format_dims(glm::ivec3 dims) {
    return std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z);
}

template <class T>
double typed_value(const std::byte* storage, std::size_t n) {
    return static_cast<double>(reinterpret_cast<const T*>(storage)[n]);
}

template <class T>
void store_integer(std::byte* storage, std::size_t n, double v) {
    constexpr double lo = std::numeric_limits<T>::lowest();
    constexpr double hi = std::numeric_limits<T>::max();
    const double clamped = std::isnan(v) ? 0.0 : std::clamp(std::round(v), lo, hi);
    reinterpret_cast<T*>(storage)[n] = static_cast<T>(clamped);
}
}  // namespace

Volume::Volume(glm::ivec3 dims, ScalarType type, glm::dvec3 spacing, glm::dvec3 origin)
    : VolumeGrid(dims, spacing, origin), type_(type) {
    const auto bytes = volume_size_bytes(dims, type);
    if (!bytes || *bytes > std::numeric_limits<std::size_t>::max() / 2)
        throw Error("volume of " + format_dims(dims) + " " + std::string(to_string(type)) + " overflows");
    // Padded to a multiple of 4 bytes so typed access through reinterpret_cast stays aligned.
    storage_.resize((static_cast<std::size_t>(*bytes) + 3) / 4 * 4);
}

template <class T>
std::span<T> Volume::data() {
    assert(sizeof(T) == scalar_size(type_));
    return {reinterpret_cast<T*>(storage_.data()), voxel_count()};
}
template <class T>
std::span<const T> Volume::data() const {
    assert(sizeof(T) == scalar_size(type_));
    return {reinterpret_cast<const T*>(storage_.data()), voxel_count()};
}
template std::span<std::uint8_t> Volume::data<std::uint8_t>();
template std::span<std::uint16_t> Volume::data<std::uint16_t>();
template std::span<std::int16_t> Volume::data<std::int16_t>();
template std::span<float> Volume::data<float>();
template std::span<const std::uint8_t> Volume::data<std::uint8_t>() const;
template std::span<const std::uint16_t> Volume::data<std::uint16_t>() const;
template std::span<const std::int16_t> Volume::data<std::int16_t>() const;
template std::span<const float> Volume::data<float>() const;

double Volume::value(std::size_t n) const {
    assert(n < voxel_count());
    switch (type_) {
    case ScalarType::uint8: return typed_value<std::uint8_t>(storage_.data(), n);
    case ScalarType::uint16: return typed_value<std::uint16_t>(storage_.data(), n);
    case ScalarType::int16: return typed_value<std::int16_t>(storage_.data(), n);
    case ScalarType::float32: return typed_value<float>(storage_.data(), n);
    }
    return 0.0;
}

double Volume::value(int i, int j, int k) const {
    assert(i >= 0 && j >= 0 && k >= 0 && i < dims().x && j < dims().y && k < dims().z);
    return value(index(i, j, k));
}

void Volume::set_value(int i, int j, int k, double v) {
    assert(i >= 0 && j >= 0 && k >= 0 && i < dims().x && j < dims().y && k < dims().z);
    const std::size_t n = index(i, j, k);
    switch (type_) {
    case ScalarType::uint8: store_integer<std::uint8_t>(storage_.data(), n, v); break;
    case ScalarType::uint16: store_integer<std::uint16_t>(storage_.data(), n, v); break;
    case ScalarType::int16: store_integer<std::int16_t>(storage_.data(), n, v); break;
    case ScalarType::float32: reinterpret_cast<float*>(storage_.data())[n] = static_cast<float>(v); break;
    }
}

VolumeStatistics Volume::statistics() const {
    VolumeStatistics stats;
    if (type_ != ScalarType::float32) {
        // Integer voxels are all finite: a plain min-max reduction, which the compiler vectorises (it was a fifth of
        // the set-up before the first image, at 17 instructions a voxel through double and isnan/isinf).
        auto range = [&](auto span) {
            using T = typename decltype(span)::value_type;
            T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
            for (const T v : span) {
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
            stats.finite_count = span.size();
            if (!span.empty()) {
                stats.min = lo;
                stats.max = hi;
            }
        };
        if (type_ == ScalarType::uint8) range(data<std::uint8_t>());
        else if (type_ == ScalarType::uint16) range(data<std::uint16_t>());
        else range(data<std::int16_t>());
        return stats;
    }
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    for (const float raw : data<float>()) {
        const double v = static_cast<double>(raw);
        if (std::isnan(v)) {
            ++stats.nan_count;
        } else if (std::isinf(v)) {
            ++stats.inf_count;
        } else {
            ++stats.finite_count;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    if (stats.finite_count > 0) {
        stats.min = lo;
        stats.max = hi;
    }
    return stats;
}

}  // namespace volren
