#include "sampling_pilot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include <volren/core/error.h>
#include <volren/core/sampling_budget.h>
#include <volren/core/stopwatch.h>

#include "raycaster_data.h"

namespace volren::cpu {

namespace {

std::string format(double value) {
    std::ostringstream out;
    out << std::setprecision(3) << value;
    return out.str();
}

}  // namespace

void refine_sampling_by_pilot(const CpuRaycaster& raycaster, CpuRaycasterData& data, const Scene& scene) {
    if (!data.plan.sampling_choice || data.plan.classification != Classification::post) return;
    SamplingChoice& choice = *data.plan.sampling_choice;
    const auto start = Clock::now();
    const double budget = choice.max_error;

    const PilotImageSize size = sampling_pilot_image(scene.image.width, scene.image.height);
    ImageSettings settings = scene.image;
    settings.width = size.width;
    settings.height = size.height;
    const Camera camera = resolve_camera(scene);
    SamplingPilot pilot;
    pilot.width = size.width;
    pilot.height = size.height;
    auto render_at = [&](double step, double termination) {
        data.set_sampling(step, termination);
        RenderStats stats;
        Image image = raycaster.render(camera, settings, {}, &stats);
        pilot.samples += stats.samples;
        return image;
    };

    // Candidate steps from 4 h down to h / 2 around the model's h, sqrt(2) apart (the coarse ones are cheap), and a
    // reference (below).
    const double termination = choice.early_termination;
    pilot.steps = sampling_pilot_steps(choice.model_step);
    std::vector<Image> images;
    for (const double step : pilot.steps)
        images.push_back(render_at(step, termination));
    // The reference: pilot_reference_ratio times finer in step and in what early termination leaves out (the error
    // it drops grows with 1 - t); switching termination off altogether would cost a full traversal of every ray.
    const double reference_step = std::max(choice.model_step / pilot_reference_ratio, finest_pilot_step);
    const double reference_termination = termination < 1.0 ? 1.0 - (1.0 - termination) / pilot_reference_ratio : 1.0;
    const Image reference = render_at(reference_step, reference_termination);
    // The reference errs too: with an error that grows at least linearly with the step and with 1 - t,
    // E(ref) <= f E(h) for f the larger of the two ratios, so E(h) <= |I(h) - I(ref)| / (1 - f).
    for (std::size_t n = 0; n < images.size(); ++n) {
        const double ratio = std::max(reference_step / pilot.steps[n], 1.0 / pilot_reference_ratio);
        pilot.errors.push_back(rgb_rmse(images[n], reference) / (1.0 - ratio));
    }
    pilot.reference_step = reference_step;

    // The largest candidate within the target, then a power law towards the next coarser one (which exceeds the
    // target): E(h) = E_fine (h / h_fine)^p with p from the two measurements.
    const double target = pilot_safety * budget;
    std::size_t meets = pilot.steps.size();
    for (std::size_t n = 0; n < pilot.steps.size() && meets == pilot.steps.size(); ++n)
        if (pilot.errors[n] <= target) meets = n;
    double step = pilot.steps.back(), estimated = 0.0, chosen_termination = termination;
    std::string how;
    if (meets == pilot.steps.size()) {
        // Not even h / 2 meets the target (the model under-estimated): the reference's configuration does.
        step = reference_step;
        chosen_termination = reference_termination;
        estimated = target;
        how = "no candidate met the target: the reference's step and termination";
    } else if (meets == 0) {
        step = pilot.steps[0];
        estimated = pilot.errors[0];
        how = "the coarsest candidate meets the target";
    } else {
        const double fine = pilot.errors[meets], coarse = pilot.errors[meets - 1];
        step = pilot.steps[meets];
        estimated = fine;
        if (fine > 0.0 && coarse > fine) {
            const double order = std::log2(coarse / fine) * 2.0;  // the candidates are sqrt(2) apart
            step = std::min(pilot.steps[meets - 1], pilot.steps[meets] * std::pow(target / fine, 1.0 / order));
            estimated = fine * std::pow(step / pilot.steps[meets], order);
        }
        how = "between steps " + format(pilot.steps[meets]) + " (RMSE " + format(fine) + ") and " +
              format(pilot.steps[meets - 1]) + " (" + format(coarse) + ")";
    }
    step = std::clamp(step, smallest_chosen_step, largest_chosen_step);

    data.set_sampling(step, chosen_termination);
    pilot.seconds = seconds_since(start);
    choice.step = step;
    choice.early_termination = chosen_termination;
    choice.estimated_error = estimated;
    choice.reason += "; measured by the pilot on " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                     " rays at " + std::to_string(pilot.steps.size()) + " steps from " + format(pilot.steps[0]) +
                     " to " + format(pilot.steps.back()) + " voxels against one at " + format(reference_step) + ": " +
                     how + " (target " + format(target) + "; the model's step was " + format(choice.model_step) + ")";
    data.stages.push_back({"sampling_pilot", pilot.seconds,
                           std::uint64_t(images.size() + 1) * size.width * size.height * sizeof(glm::vec4), false});
    data.setup_seconds += pilot.seconds;
    choice.pilot = std::move(pilot);
    data.plan.step = step;
    data.plan.early_termination = chosen_termination;
    data.plan.step_reason = "chosen for sampling.max_error, measured by the pilot";
}

}  // namespace volren::cpu
