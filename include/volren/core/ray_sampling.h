#pragma once
// The rules every renderer samples a ray by: the world step a scene's sampling.step gives, and the opacity at which
// a ray stops.

#include <optional>
#include <string>
#include <string_view>

#include <volren/core/volume_grid.h>

namespace volren {

/// A bound on the work per ray, so that an absurdly small step is an error rather than a frame that never ends
/// (and the per-ray sample count stays within an int).
inline constexpr double max_samples_per_ray = 1e8;

/// Empty-space skipping's macrocells are this many voxels on an edge on every renderer (the CPU's MacrocellGrid,
/// glray's compute passes, the render plan's memory estimate).
inline constexpr int macrocell_size = 8;

/// The slicing renderers build each frame's slice polygons in memory (up to 12 vertices, 144 bytes, a slice): a
/// bound on their slices through the volume keeps that within 15 MB.
inline constexpr double max_slices_per_frame = 1e5;

/// The world step for step_voxels (sampling.step, in units of the volume's smallest spacing). Throws volren::Error
/// naming sampling.step when it is not a positive finite number, or when a ray along the volume's diagonal would
/// take more than max_samples samples (max_samples_per_ray; the slicing renderers pass max_slices_per_frame and
/// "slices" as what they count).
double checked_step_world(const VolumeGrid& volume, double step_voxels, double max_samples = max_samples_per_ray,
                          std::string_view counted = "samples per ray");

/// What checked_step_world would refuse, without the key ("1e-07 voxels would take more than ..."); nullopt when
/// the step is usable.
std::optional<std::string> step_problem(const VolumeGrid& volume, double step_voxels,
                                        double max_samples = max_samples_per_ray,
                                        std::string_view counted = "samples per ray");

/// The opacity the renderers compare a ray's with to stop it: sampling.early_termination, except that 1 switches
/// termination off (every sample is taken even once a ray is opaque, what the thesis's "ERT off" sample counts
/// measure): opacity never exceeds 1, so the 2 returned then is never reached.
float termination_threshold(double early_termination);

}  // namespace volren
