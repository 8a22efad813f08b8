#include <volren/core/prepared_volume.h>

#include <algorithm>

#include <glm/geometric.hpp>

#include <volren/core/stopwatch.h>

namespace volren {

PreparedVolume::PreparedVolume(std::shared_ptr<const Volume> volume) : volume_(std::move(volume)) {
    auto stage = Clock::now();
    statistics_ = volume_->statistics();
    stages_.push_back({"value_range", seconds_since(stage), 0, false});
    if (volume_->type() == ScalarType::uint16 || volume_->type() == ScalarType::int16) {
        stage = Clock::now();
        converted_voxels_.resize(volume_->voxel_count());
        for (std::size_t n = 0; n < converted_voxels_.size(); ++n)
            converted_voxels_[n] = static_cast<float>(volume_->value(n));
        stages_.push_back({"float_conversion", seconds_since(stage), converted_voxels_.size() * sizeof(float), false});
    }
}

void PreparedVolume::prepare_gradients(GradientOperator gradient_operator) {
    if (has_gradients()) return;
    const auto stage = Clock::now();
    gradients_ = compute_gradients(*volume_, gradient_operator);
    max_gradient_magnitude_ = 0.0f;
    for (const glm::vec3& g : gradients_)
        max_gradient_magnitude_ = std::max(max_gradient_magnitude_, glm::length(g));
    gradient_seconds_ = seconds_since(stage);
    stages_.push_back({"gradients", gradient_seconds_, gradients_.size() * sizeof(glm::vec3), false});
}

const float* PreparedVolume::float_voxels() const {
    if (volume_->type() == ScalarType::float32) return volume_->data<float>().data();
    return converted_voxels_.empty() ? nullptr : converted_voxels_.data();
}

}  // namespace volren
