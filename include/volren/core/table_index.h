#pragma once
// How a value finds its entry in a classification table: the one index mapping every table and every shader use.

namespace volren {

/// The nearest entry of a table for a value: clamp((value - minimum) * scale + 0.5, 0, last), truncated; scale is
/// (entries - 1) / (the table's value range), computed in double and rounded to float once, by the table. The CPU
/// tables apply it themselves; the GL renderers upload the three numbers as a vec3 for shaders/table_index.glsl.
struct TableIndex {
    float minimum = 0.0f;
    float scale = 0.0f;
    float last = 0.0f;
};

}  // namespace volren
