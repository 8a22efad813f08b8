#pragma once
// Internal: the sampling pilot behind `"sampling": {"max_error": ...}` on the CPU raycaster (docs/effects.md
// section 5).
//
// The error model (include/volren/core/sampling_budget.h) is an a-priori upper bound from the volume's and the transfer
// function's frequency content; it cannot see occlusion or shading, and over-estimates the error of some scenes by
// a factor of 2 to 4. The pilot measures instead. It renders the scene through its own camera on a lattice of about
// 1024 rays (the error is a property of each ray, so a coarse lattice of the same view estimates the image's RMSE)
// at candidate steps sqrt(2) apart from 4 h down to h / 2 around the model's step h, with the chosen termination
// threshold (so that termination's share is included), and once at h / pilot_reference_ratio with 1 - t that much
// smaller:
// the reference. The chosen step is the largest candidate whose error against the reference meets pilot_safety
// of the budget, interpolated as a power law towards the next coarser one. Successive differences alone (Richardson
// extrapolation, no reference) were tried first and under-estimated the error of the high-frequency ramp by 20%:
// its order of convergence is not constant.

#include <volren/cpu/raycaster.h>
#include <volren/core/scene.h>

namespace volren {
class CpuRaycasterData;
}

namespace volren::cpu {

/// Refines data.plan's sampling choice (post classification only; the model's step stays otherwise) by rendering
/// through `raycaster`, whose data `data` is; data's step, termination threshold and table are left at the refined
/// choice. Records a "sampling_pilot" stage.
void refine_sampling_by_pilot(const CpuRaycaster& raycaster, CpuRaycasterData& data, const Scene& scene);

}  // namespace volren::cpu
