#pragma once
// The volume's histograms the transfer-function editor is drawn over: value, and value x gradient magnitude.

#include <cstdint>
#include <vector>

#include <volren/core/gradient.h>
#include <volren/core/volume.h>

namespace volren::viewer {

struct Histograms {
    double value_min = 0.0, value_max = 1.0;  ///< the finite data range (widened by 1 when degenerate)
    double gradient_max = 1.0;                ///< largest gradient magnitude, world units
    int value_bins = 256;
    int gradient_bins = 64;
    std::vector<std::uint64_t> value;           ///< value_bins counts
    std::vector<std::uint64_t> value_gradient;  ///< value_bins x gradient_bins, value fastest
    std::uint64_t value_peak = 1, value_gradient_peak = 1;
};

/// Counts the finite voxels; gradients with the given operator (the scene's).
Histograms compute_histograms(const Volume& volume, GradientOperator op);

}  // namespace volren::viewer
