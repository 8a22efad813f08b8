#pragma once
// Internal: the constants the C++ side and the shaders share, defined once here (or in core) and prepended to every
// shader as #defines by gl::Program (gl_program.cpp), so that no shader restates one by comment.

#include <vector>

#include "gl_program.h"

namespace volren::gl {

/// glray's per-row counters (shaders/raycast.frag.glsl, the Counters buffer): samples (low, high word), skipped
/// (low, high), rays that entered, rays terminated early.
inline constexpr int raycast_counters_per_row = 6;

/// PREINTEGRATION_PIECES (PreintegrationTable::segment_pieces), MACROCELL_SIZE (macrocell_size, ray_sampling.h),
/// COUNTERS_PER_ROW (raycast_counters_per_row).
std::vector<ShaderDefine> shader_constants();

}  // namespace volren::gl
