#pragma once
// An error budget instead of a step (`"sampling": {"max_error": ...}`, docs/effects.md section 5): the step and
// the classification are chosen from the frequency content of the volume and of the transfer function.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <volren/core/scene.h>

namespace volren {

/// How fast the classified signal varies along a ray, measured on the scene's loaded volume (per voxel of the
/// smallest spacing). Engel, Kraus & Ertl 2001 ("High-quality pre-integrated volume rendering using
/// hardware-accelerated pixel shading", section 2) and Engel et al., "Real-Time Volume Graphics" (2006) ch. 9:
/// post-classification samples the composition TF(s(x)), whose bandwidth is about the product of the volume's
/// and the transfer function's; pre-integration integrates the transfer function exactly between two samples for a
/// linear s, which removes the transfer function's limit and leaves the volume's departure from linearity.
struct SignalRates {
    /// Total variation of the classified (opacity, opacity-weighted colour) across one voxel along the gradient,
    /// |TF| variation over [s - |grad s|/2, s + |grad s|/2], averaged over the voxels where it is non-zero: the
    /// rate a post-classified ray lattice must resolve (what limits its step).
    double post_per_voxel = 0.0;
    /// The transfer function's slope (per data unit) times |d^2 s / dx^2| (data units per voxel^2), averaged likewise:
    /// how far the classified value drifts from a linear s within a segment, what limits a pre-integrated step.
    double preintegrated_per_voxel_squared = 0.0;
    /// The largest variation of the classified signal within one bin of the pre-integration table (its
    /// resolution): what pre-integration cannot resolve however small the step.
    double table_bin_variation = 0.0;
    double visible_fraction = 0.0;  ///< fraction of the probed voxels where the classified signal varies
    std::size_t probed_voxels = 0;
};

SignalRates estimate_signal_rates(const Scene& scene);

/// The calibrated error model (src/core/sampling_budget.cpp; figures in docs/effects.md section 5). With
/// x = step * post_per_voxel, a post-classified render's RMSE against the converged image is at most
/// post_first_order * x + post_second_order * x^2; a pre-integrated one's is at most
/// preintegrated_floor_per_bin_variation * table_bin_variation + preintegrated_constant * step^1.5 *
/// preintegrated_per_voxel_squared; early termination at threshold t adds at most termination_constant * (1 - t).
struct ErrorModel {
    double post_first_order = 0.028;
    double post_second_order = 0.30;
    double preintegrated_constant = 0.07;
    double preintegrated_floor_per_bin_variation = 0.023;
    double termination_constant = 0.25;
};
inline constexpr ErrorModel error_model{};

/// Steps are chosen within [smallest_chosen_step, largest_chosen_step] voxels.
constexpr double smallest_chosen_step = 1.0 / 16.0;
constexpr double largest_chosen_step = 2.0;

/// What the CPU raycaster's sampling pilot measured (src/cpu/sampling_pilot.h): the scene, through its own camera,
/// on a coarse pixel lattice at candidate steps around the model's and at a fine reference step with early
/// termination leaving out less.
struct SamplingPilot {
    int width = 0, height = 0;   ///< the pilot images
    std::vector<double> steps;   ///< candidate steps (voxels), coarsest first
    std::vector<double> errors;  ///< each candidate's RMSE against the reference, corrected for the reference's own
    double reference_step = 0.0;
    std::uint64_t samples = 0;  ///< taken by all the pilot renders together
    double seconds = 0.0;
};

struct SamplingChoice {
    double max_error = 0.0;
    double step = 0.5;  ///< voxels
    Classification classification = Classification::post;
    double early_termination = 0.99;
    double estimated_error = 0.0;     ///< the model's RMSE at the chosen configuration
    double post_step = 0.5;           ///< the step post-classification would need
    double preintegrated_step = 0.0;  ///< 0: pre-integration not available (or its table alone exceeds the budget)
    double model_step = 0.5;          ///< the error model's step, before a pilot refined it
    SignalRates rates;
    std::optional<SamplingPilot> pilot;  ///< set once a CPU raycaster has measured the step (post classification)
    std::string reason;
};

/// The sampling pilot's images: the scene's view on every stride-th pixel of each axis, the stride chosen so that a
/// pilot image has about pilot_pixels (all of a smaller image). The error is a property of each ray, so a coarse
/// lattice of the same view estimates the image's RMSE; 32 x 32 rays keep it within 7% of the 96 x 96 image's on
/// the bundled scenes (docs/effects.md section 5), and the pilot's cost does not grow with the image.
constexpr int pilot_pixels = 1024;
struct PilotImageSize {
    int width = 0, height = 0;
};
PilotImageSize sampling_pilot_image(int width, int height);
/// Fraction of the budget the pilot's measured error may use: the rest covers the lattice's sampling of the image's
/// rays (at 32 x 32 rays it under-estimated the 96 x 96 images' RMSE by at most 7% on the fitted scenes, by 18% on
/// the held-out engine_paraview_preset, which 0.85 did not cover: tests/cpu/max_error_test.cpp).
constexpr double pilot_safety = 0.8;
/// The pilot's reference step is the model's divided by this.
constexpr double pilot_reference_ratio = 8.0;
/// The reference's step is never finer than this.
constexpr double finest_pilot_step = 1.0 / 64.0;
/// The pilot's candidate steps for the model's step h, coarsest first: sqrt(2) apart from 4 h down to h / 2 (within
/// [smallest_chosen_step, largest_chosen_step]). It holds their images and the reference's at once.
std::vector<double> sampling_pilot_steps(double model_step);

/// The cheapest configuration (fewest samples) the model expects to stay within max_error for the scene. Requires
/// scene.volume and scene.sampling.max_error. The model is an upper bound calibrated on the bundled scenes and
/// conservative on most; the CPU raycaster refines a post-classified choice by measuring (SamplingPilot).
SamplingChoice choose_sampling(const Scene& scene);

}  // namespace volren
