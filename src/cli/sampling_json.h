#pragma once
// The `sampling` object of `volren plan --json` and `volren render --stats`: what sampling.max_error chose and why.

#include <nlohmann/json.hpp>

#include <volren/core/sampling_budget.h>

namespace volren::cli {

inline nlohmann::json sampling_choice_json(const SamplingChoice& choice) {
    nlohmann::json fields = {{"max_error", choice.max_error},
                             {"step", choice.step},
                             {"classification", std::string(to_string(choice.classification))},
                             {"early_termination", choice.early_termination},
                             {"estimated_error", choice.estimated_error},
                             {"model_step", choice.model_step},
                             {"post_step", choice.post_step},
                             {"preintegrated_step", choice.preintegrated_step},
                             {"post_rate_per_voxel", choice.rates.post_per_voxel},
                             {"preintegrated_rate_per_voxel_squared", choice.rates.preintegrated_per_voxel_squared},
                             {"reason", choice.reason}};
    if (choice.pilot)
        fields["pilot"] = {{"width", choice.pilot->width},
                           {"height", choice.pilot->height},
                           {"steps", choice.pilot->steps},
                           {"errors", choice.pilot->errors},
                           {"reference_step", choice.pilot->reference_step},
                           {"samples", choice.pilot->samples},
                           {"seconds", choice.pilot->seconds}};
    return fields;
}

}  // namespace volren::cli
