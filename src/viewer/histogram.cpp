#include "histogram.h"

#include <algorithm>
#include <cmath>

namespace volren::viewer {

Histograms compute_histograms(const Volume& volume, GradientOperator op) {
    Histograms h;
    const VolumeStatistics statistics = volume.statistics();
    h.value_min = statistics.min;
    h.value_max = statistics.max > statistics.min ? statistics.max : statistics.min + 1.0;
    const std::vector<glm::vec3> gradients = compute_gradients(volume, op);
    double gradient_max = 0.0;
    for (const glm::vec3& g : gradients) {
        const double magnitude = std::sqrt(double(g.x) * g.x + double(g.y) * g.y + double(g.z) * g.z);
        if (std::isfinite(magnitude)) gradient_max = std::max(gradient_max, magnitude);
    }
    h.gradient_max = gradient_max > 0.0 ? gradient_max : 1.0;
    h.value.assign(h.value_bins, 0);
    h.value_gradient.assign(static_cast<std::size_t>(h.value_bins) * h.gradient_bins, 0);
    const double value_scale = h.value_bins / (h.value_max - h.value_min);
    const double gradient_scale = h.gradient_bins / h.gradient_max;
    for (std::size_t n = 0; n < volume.voxel_count(); ++n) {
        const double v = volume.value(n);
        if (!std::isfinite(v)) continue;
        const int bin = std::clamp(static_cast<int>((v - h.value_min) * value_scale), 0, h.value_bins - 1);
        ++h.value[bin];
        const glm::vec3& g = gradients[n];
        const double magnitude = std::sqrt(double(g.x) * g.x + double(g.y) * g.y + double(g.z) * g.z);
        if (!std::isfinite(magnitude)) continue;
        const int gbin = std::clamp(static_cast<int>(magnitude * gradient_scale), 0, h.gradient_bins - 1);
        ++h.value_gradient[static_cast<std::size_t>(gbin) * h.value_bins + bin];
    }
    h.value_peak = std::max<std::uint64_t>(1, *std::max_element(h.value.begin(), h.value.end()));
    h.value_gradient_peak =
        std::max<std::uint64_t>(1, *std::max_element(h.value_gradient.begin(), h.value_gradient.end()));
    return h;
}

}  // namespace volren::viewer
