#include <volren/core/sampling_budget.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>
#include <vector>

#include <volren/core/classification_table.h>
#include <volren/core/error.h>

namespace volren {

namespace {

// At most this many voxels are probed (a regular sub-lattice): the estimate is a statistic, not a pass per voxel.
constexpr double probe_budget = 262144.0;
// Points at which a 2D transfer function is evaluated across one voxel for its total variation.
constexpr int points_2d = 9;

std::string format(double value, int precision = 3) {
    std::ostringstream out;
    out << std::setprecision(precision) << value;
    return out.str();
}

/// The variation of the classified (opacity, opacity-weighted colour) from one value to another, per voxel length.
double largest_channel_change(const glm::dvec4& a, const glm::dvec4& b) {
    const glm::dvec4 associated_a(a.r * a.a, a.g * a.a, a.b * a.a, a.a);
    const glm::dvec4 associated_b(b.r * b.a, b.g * b.a, b.b * b.a, b.a);
    double change = 0.0;
    for (int c = 0; c < 4; ++c)
        change = std::max(change, std::abs(associated_a[c] - associated_b[c]));
    return change;
}

/// Total variation of a 1D transfer function over value intervals in O(1), from a prefix sum over a table whose
/// opacity is that of one voxel's length.
class TotalVariation1D {
public:
    TotalVariation1D(const TransferFunction1D& function, double value_min, double value_max, double voxel_world,
                     bool integer_data)
        : table_(function, value_min, value_max, voxel_world,
                 ClassificationTable::recommended_entries(value_min, value_max, integer_data)) {
        prefix_.assign(table_.size(), 0.0);
        for (std::size_t n = 1; n < table_.size(); ++n)
            prefix_[n] =
                prefix_[n - 1] + largest_channel_change(glm::dvec4(table_.entry(n - 1)), glm::dvec4(table_.entry(n)));
        entry_width_ = (table_.value_max() - table_.value_min()) / static_cast<double>(table_.size() - 1);
    }
    double over(double lo, double hi) const { return prefix_[index(hi)] - prefix_[index(lo)]; }

    double entry_width() const { return entry_width_; }

private:
    std::size_t index(double value) const {
        const double position = (value - table_.value_min()) / entry_width_ + 0.5;
        return static_cast<std::size_t>(std::clamp(position, 0.0, static_cast<double>(table_.size() - 1)));
    }
    ClassificationTable table_;
    std::vector<double> prefix_;
    double entry_width_ = 1.0;
};

}  // namespace

SignalRates estimate_signal_rates(const Scene& scene) {
    if (!scene.volume) throw Error("sampling.max_error: the scene's volume is not loaded");
    const Volume& volume = *scene.volume;
    const glm::ivec3 dims = volume.dims();
    SignalRates rates;
    if (dims.x < 3 || dims.y < 3 || dims.z < 3) return rates;  // no interior voxel to difference
    const glm::dvec3 spacing = volume.spacing();
    const double voxel_world = std::min({spacing.x, spacing.y, spacing.z});
    const VolumeStatistics statistics = volume.statistics();
    const double interior = double(dims.x - 2) * double(dims.y - 2) * double(dims.z - 2);
    const int stride = std::max(1, static_cast<int>(std::ceil(std::cbrt(interior / probe_budget))));

    std::optional<TotalVariation1D> variation_1d;
    if (!scene.transfer_function_2d)
        variation_1d.emplace(scene.transfer_function, statistics.min, statistics.max, voxel_world,
                             volume.type() != ScalarType::float32);
    const double unit_distance = scene.transfer_function.opacity_unit_distance;  // every type's, 2D included

    // Central differences (data units per world unit) and second differences per axis, on the probe lattice.
    struct Probe {
        double value, gradient_world, gradient_voxel, curvature_voxel;
    };
    std::vector<Probe> probes;
    double gradient_max_world = 0.0;
    for (int k = 1; k < dims.z - 1; k += stride)
        for (int j = 1; j < dims.y - 1; j += stride)
            for (int i = 1; i < dims.x - 1; i += stride) {
                const double centre = volume.value(i, j, k);
                const double xm = volume.value(i - 1, j, k), xp = volume.value(i + 1, j, k);
                const double ym = volume.value(i, j - 1, k), yp = volume.value(i, j + 1, k);
                const double zm = volume.value(i, j, k - 1), zp = volume.value(i, j, k + 1);
                const glm::dvec3 gradient((xp - xm) / (2 * spacing.x), (yp - ym) / (2 * spacing.y),
                                          (zp - zm) / (2 * spacing.z));
                const double curvature = std::max({std::abs(xp - 2 * centre + xm) / (spacing.x * spacing.x),
                                                   std::abs(yp - 2 * centre + ym) / (spacing.y * spacing.y),
                                                   std::abs(zp - 2 * centre + zm) / (spacing.z * spacing.z)});
                const double magnitude =
                    std::sqrt(gradient.x * gradient.x + gradient.y * gradient.y + gradient.z * gradient.z);
                if (!std::isfinite(centre) || !std::isfinite(magnitude) || !std::isfinite(curvature)) continue;
                probes.push_back({centre, magnitude, magnitude * voxel_world, curvature * voxel_world * voxel_world});
                gradient_max_world = std::max(gradient_max_world, magnitude);
            }

    double post_sum = 0.0, preintegrated_sum = 0.0;
    std::size_t varying = 0;

    for (const Probe& probe : probes) {
        // The values a ray crosses within one voxel of this one, along the gradient (the steepest direction).
        const double half = 0.5 * probe.gradient_voxel;
        double change = 0.0;
        if (variation_1d) {
            change = variation_1d->over(probe.value - half, probe.value + half);
        } else {
            auto classified = [&](double value) {
                glm::dvec4 c = evaluate(*scene.transfer_function_2d, value, probe.gradient_world, gradient_max_world);
                c.a = corrected_opacity(c.a, voxel_world, unit_distance);
                return c;
            };
            glm::dvec4 previous = classified(probe.value - half);
            for (int n = 1; n < points_2d; ++n) {
                const glm::dvec4 next = classified(probe.value - half + 2 * half * n / (points_2d - 1));
                change += largest_channel_change(previous, next);
                previous = next;
            }
        }
        if (!(change > 0.0)) continue;
        ++varying;
        post_sum += change;

        // Pre-integration's drift: the transfer function's mean slope over the crossed values (per data unit) times
        // the second difference (how far s departs from the linear ramp the table assumes).
        const double width = std::max(2 * half, variation_1d ? variation_1d->entry_width() : 1.0);
        preintegrated_sum += change / width * probe.curvature_voxel;
    }
    rates.probed_voxels = probes.size();
    if (variation_1d) {
        // The pre-integration table's bins: (max - min) / (resolution - 1) apart (docs/scene-format.md 8.1).
        const double bin = (statistics.max - statistics.min) / double(scene.preintegration.resolution - 1);
        for (std::size_t n = 0; n + 1 < scene.preintegration.resolution; ++n)
            rates.table_bin_variation =
                std::max(rates.table_bin_variation,
                         variation_1d->over(statistics.min + n * bin, statistics.min + (n + 1) * bin));
    }
    if (varying > 0) {
        rates.post_per_voxel = post_sum / varying;
        rates.preintegrated_per_voxel_squared = preintegrated_sum / varying;
        rates.visible_fraction = double(varying) / double(probes.size());
    }
    return rates;
}

PilotImageSize sampling_pilot_image(int width, int height) {
    const double pixels = double(width) * double(height);
    const int stride = std::max(1, static_cast<int>(std::floor(std::sqrt(pixels / pilot_pixels))));
    return {(width + stride - 1) / stride, (height + stride - 1) / stride};
}

std::vector<double> sampling_pilot_steps(double model_step) {
    const double coarsest = std::min(4.0 * model_step, largest_chosen_step);
    const double finest = std::max(model_step / 2.0, smallest_chosen_step);
    std::vector<double> steps;
    for (double step = coarsest; step >= finest * (1.0 - 1e-9); step /= std::sqrt(2.0))
        steps.push_back(step);
    return steps;
}

SamplingChoice choose_sampling(const Scene& scene) {
    if (!scene.sampling_max_error) throw Error("sampling.max_error: not set");
    const ErrorModel& model = error_model;
    SamplingChoice choice;
    choice.max_error = *scene.sampling_max_error;
    choice.rates = estimate_signal_rates(scene);
    const SignalRates& rates = choice.rates;
    const double budget = choice.max_error;

    // Early termination leaves out at most 1 - t of what lies behind: a quarter of the budget, unless the scene's
    // own threshold is stricter (or off).
    choice.early_termination =
        scene.sampling.early_termination >= 1.0
            ? 1.0
            : std::max(scene.sampling.early_termination, 1.0 - budget / (4.0 * model.termination_constant));
    const double termination_error =
        choice.early_termination >= 1.0 ? 0.0 : model.termination_constant * (1.0 - choice.early_termination);
    const double sampling_budget = budget - termination_error;

    auto clamp_step = [](double step) {
        return std::isfinite(step) ? std::clamp(step, smallest_chosen_step, largest_chosen_step) : largest_chosen_step;
    };
    // Post: solve post_first_order * x + post_second_order * x^2 = sampling_budget for x = step * rate.
    const double a = model.post_second_order, b = model.post_first_order;
    const double x = (-b + std::sqrt(b * b + 4 * a * sampling_budget)) / (2 * a);
    choice.post_step = clamp_step(x / rates.post_per_voxel);
    auto post_error = [&](double step) {
        const double xs = step * rates.post_per_voxel;
        return b * xs + a * xs * xs;
    };
    // Pre-integration: exact for a linear s between samples (Engel et al. 2001), so only the volume's curvature and
    // the table's resolution remain.
    const bool preintegration_available =
        !scene.transfer_function_2d &&
        (scene.optics == Optics::emission_absorption || scene.optics == Optics::absorption) &&
        (scene.classification == Classification::post || scene.classification == Classification::preintegrated);
    const double table_error = model.preintegrated_floor_per_bin_variation * rates.table_bin_variation;
    auto preintegrated_error = [&](double step) {
        return table_error + model.preintegrated_constant * std::pow(step, 1.5) * rates.preintegrated_per_voxel_squared;
    };
    if (preintegration_available && table_error < sampling_budget)
        choice.preintegrated_step = clamp_step(std::pow(
            (sampling_budget - table_error) / (model.preintegrated_constant * rates.preintegrated_per_voxel_squared),
            2.0 / 3.0));
    const bool keep_preintegrated = scene.classification == Classification::preintegrated;
    if (keep_preintegrated && choice.preintegrated_step == 0.0) choice.preintegrated_step = smallest_chosen_step;
    // A pre-integrated segment costs more than a post sample: at the same step it took 2.2 times the samples on the
    // head (MaxErrorScenes.ChosenConfiguration... prints them; less empty space is skipped per segment), so it must
    // allow a step preintegrated_cost_factor times longer to be the cheaper configuration.
    constexpr double preintegrated_cost_factor = 2.5;
    const bool use_preintegrated =
        preintegration_available &&
        (keep_preintegrated || choice.preintegrated_step > preintegrated_cost_factor * choice.post_step);

    const std::string signal = "classified signal varies " + format(rates.post_per_voxel) + " per voxel over " +
                               format(100 * rates.visible_fraction, 2) + "% of the voxels";
    if (use_preintegrated) {
        choice.classification = Classification::preintegrated;
        choice.step = choice.preintegrated_step;
        choice.estimated_error = preintegrated_error(choice.step) + termination_error;
        choice.reason =
            "max_error " + format(budget) + ": " + signal + "; " +
            (keep_preintegrated
                 ? std::string("the scene's preintegrated classification")
                 : "the transfer function dominates (post would need " + format(choice.post_step) + " voxels)") +
            ", pre-integration leaves the volume's curvature (" + format(rates.preintegrated_per_voxel_squared) +
            " per voxel^2) and its table (" + format(table_error) + ")";
    } else {
        choice.classification = scene.classification;
        choice.step = choice.post_step;
        choice.estimated_error = post_error(choice.step) + termination_error;
        choice.reason = "max_error " + format(budget) + ": " + signal;
        if (preintegration_available && choice.preintegrated_step > 0.0)
            choice.reason += "; pre-integration would need " + format(choice.preintegrated_step) + " voxels";
        else if (preintegration_available) choice.reason += "; pre-integration's table alone would exceed the budget";
        else if (scene.transfer_function_2d) choice.reason += "; pre-integration needs a 1d transfer function";
    }
    if (choice.step == largest_chosen_step) choice.reason += " (step capped at " + format(largest_chosen_step) + ")";
    if (choice.step == smallest_chosen_step)
        choice.reason += " (step limited to " + format(smallest_chosen_step) + ": the budget may not be met)";
    choice.model_step = choice.step;
    return choice;
}

}  // namespace volren
