#pragma once
// What every renderer prepares of a volume before it classifies anything: its finite value range, its voxels as
// float where the renderer cannot read them directly, and (when the render plan needs them: shading, a 2D transfer
// function) its gradients and their largest magnitude. The CPU raycaster reads it; the GL renderers upload it. It
// depends on the volume and the gradient operator only: a new transfer function keeps it
// (Renderer::set_transfer_functions).

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include <volren/core/gradient.h>
#include <volren/core/render_stats.h>
#include <volren/core/volume.h>

namespace volren {

class PreparedVolume {
public:
    /// Measures the value range and makes the float copy of 16-bit data; gradients only when asked.
    explicit PreparedVolume(std::shared_ptr<const Volume> volume);

    /// Computes the gradients with this operator (Volume -> world-unit central differences, Sobel or
    /// Zucker-Hummel, gradient.h) and their largest magnitude, once: a second call does nothing.
    void prepare_gradients(GradientOperator gradient_operator);

    const Volume& volume() const { return *volume_; }
    const std::shared_ptr<const Volume>& shared_volume() const { return volume_; }
    const VolumeStatistics& statistics() const { return statistics_; }
    /// The voxels as float: the volume's own for float32, the copy for uint16 and int16; null for uint8, which
    /// the CPU reads directly (a GL upload converts it into its texture).
    const float* float_voxels() const;
    bool has_gradients() const { return !gradients_.empty(); }
    const std::vector<glm::vec3>& gradients() const { return gradients_; }
    /// 0 without gradients.
    float max_gradient_magnitude() const { return max_gradient_magnitude_; }
    /// The stages that ran, as RenderStats lists them: value_range, float_conversion (16-bit data), gradients.
    const std::vector<StageMeasurement>& stages() const { return stages_; }
    double gradient_seconds() const { return gradient_seconds_; }

private:
    std::shared_ptr<const Volume> volume_;
    VolumeStatistics statistics_;
    std::vector<float> converted_voxels_;
    std::vector<glm::vec3> gradients_;
    float max_gradient_magnitude_ = 0.0f;
    std::vector<StageMeasurement> stages_;
    double gradient_seconds_ = 0.0;
};

}  // namespace volren
