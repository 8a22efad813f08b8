#include <volren/core/ray_sampling.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include <glm/geometric.hpp>

#include <volren/core/error.h>

namespace volren {

std::optional<std::string> step_problem(const VolumeGrid& volume, double step_voxels, double max_samples,
                                        std::string_view counted) {
    const glm::dvec3 spacing = volume.spacing();
    const double world = step_voxels * std::min({spacing.x, spacing.y, spacing.z});
    if (!(world > 0.0) || !std::isfinite(world)) return "gives a world step that is not a positive number";
    const glm::dvec3 extent = volume.bounds_max() - volume.bounds_min();
    if (!(glm::length(extent) / world > max_samples)) return std::nullopt;
    std::ostringstream message;
    message << std::setprecision(6) << step_voxels << " voxels would take more than 1e"
            << std::lround(std::log10(max_samples)) << " " << counted << " through this volume";
    return message.str();
}

double checked_step_world(const VolumeGrid& volume, double step_voxels, double max_samples, std::string_view counted) {
    if (const auto problem = step_problem(volume, step_voxels, max_samples, counted))
        throw Error("sampling.step: " + *problem);
    const glm::dvec3 spacing = volume.spacing();
    return step_voxels * std::min({spacing.x, spacing.y, spacing.z});
}

float termination_threshold(double early_termination) {
    return early_termination >= 1.0 ? 2.0f : static_cast<float>(early_termination);
}

}  // namespace volren
