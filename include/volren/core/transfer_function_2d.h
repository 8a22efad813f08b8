#pragma once
// Transfer functions over (data value, gradient magnitude): Levoy's isovalue contours and region boundaries, and
// Kniss-style 2D widgets, baked into a table for the raycaster.

#include <cstddef>
#include <cstdint>
#include <variant>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <volren/core/table_index.h>

namespace volren {

/// One isovalue surface of Levoy 1988, eq. 4.1 (his "isovalue contour surface").
struct IsovalueSurface {
    double value = 0.0;   ///< f_v, the isovalue
    glm::dvec3 rgb{1.0};  ///< linear colour in [0,1]
    double alpha = 1.0;   ///< a_v, the opacity at the surface, in [0,1]
    double width = 1.0;   ///< r, the surface's thickness in world units (> 0)
};

/// Several surfaces combined by Levoy's eq. 4.2: alpha = 1 - prod(1 - alpha_n); colour is the alpha-weighted mean.
struct IsovalueContours {
    std::vector<IsovalueSurface> surfaces;
};

/// A material of Levoy 1988, eq. 4.3 (region boundary surfaces).
struct RegionMaterial {
    double value = 0.0;  ///< f_vn, strictly increasing across the list
    glm::dvec3 rgb{1.0};
    double alpha = 1.0;  ///< a_vn
};

/// Between consecutive materials the opacity is interpolated in the value and scaled by the gradient magnitude
/// normalised to [0,1] by the volume's largest gradient magnitude (eq. 4.3 with |grad f| / max |grad f|); colour is
/// interpolated in the value. Outside [first value, last value] the opacity is 0.
struct RegionBoundaries {
    std::vector<RegionMaterial> materials;
};

/// A Kniss-style widget over (value, gradient magnitude).
struct Widget2D {
    enum class Shape { rectangle, triangle };
    Shape shape = Shape::rectangle;
    /// rectangle: the value interval. triangle: the value interval of its base, at gradient_range.y; the apex sits
    /// at (midpoint of value_range, gradient_range.x), so the triangle widens with the gradient magnitude.
    glm::dvec2 value_range{0.0, 1.0};
    glm::dvec2 gradient_range{0.0, 1.0};  ///< gradient magnitude interval, world units (value per world unit)
    glm::dvec3 rgb{1.0};
    double alpha = 1.0;
};

/// Widgets combined like surfaces: alpha = 1 - prod(1 - alpha_w) over the widgets containing the point, colour the
/// alpha-weighted mean.
struct Widgets2D {
    std::vector<Widget2D> widgets;
};

using TransferFunction2D = std::variant<IsovalueContours, RegionBoundaries, Widgets2D>;

/// (r, g, b, alpha) of the function at a value and gradient magnitude; alpha is the opacity of a slab
/// opacity_unit_distance thick, not yet corrected for a step. max_gradient_magnitude is the volume's largest
/// gradient magnitude (used by RegionBoundaries). Always finite and within [0,1], for any finite input, a zero
/// gradient included: for isovalue contours a zero gradient gives alpha_v exactly at f_v and 0 elsewhere.
glm::dvec4 evaluate(const TransferFunction2D& function, double value, double gradient_magnitude,
                    double max_gradient_magnitude);

/// The function sampled on a regular grid over [value_min, value_max] x [0, gradient_max], holding colour and the
/// opacity corrected for step_world (corrected_opacity with opacity_unit_distance).
class ClassificationTable2D {
public:
    /// value_entries, gradient_entries >= 2. A degenerate value range is widened to [value_min, value_min + 1];
    /// gradient_max <= 0 is taken as 1.
    ClassificationTable2D(const TransferFunction2D& function, double value_min, double value_max, double gradient_max,
                          double step_world, double opacity_unit_distance, std::size_t value_entries = 256,
                          std::size_t gradient_entries = 256);

    /// The nearest entry (clamped at the borders). Inputs must be finite.
    const glm::vec4& lookup(float value, float gradient_magnitude) const;

    /// True when every entry that a value in [value_lo, value_hi] and a gradient magnitude in
    /// [gradient_lo, gradient_hi] can map to through lookup() has zero opacity (empty-space skipping relies on
    /// this being conservative: it includes one extra entry on every side).
    bool transparent_over(float value_lo, float value_hi, float gradient_lo, float gradient_hi) const;

    std::size_t value_entries() const;
    std::size_t gradient_entries() const;
    double value_min() const;
    double value_max() const;
    double gradient_max() const;
    /// The mappings lookup() applies on each axis, for the shaders.
    TableIndex value_mapping() const { return {value_min_, value_scale_, value_last_}; }
    TableIndex gradient_mapping() const { return {0.0f, gradient_scale_, gradient_last_}; }

private:
    std::size_t value_index(float value) const;                  ///< the entry lookup() takes, clamped
    std::size_t gradient_index(float gradient_magnitude) const;  ///< likewise on the gradient axis

    std::vector<glm::vec4> entries_;  ///< value fastest; rgb colour, a corrected opacity
    std::size_t value_entries_, gradient_entries_;
    float value_min_, value_scale_, gradient_scale_;
    double value_max_, gradient_max_;
    float value_last_, gradient_last_;  ///< the last entry index on each axis
    /// Summed-area table of (a > 0) over the entries, (value_entries + 1) x (gradient_entries + 1), for an O(1)
    /// transparent_over().
    std::vector<std::uint32_t> opaque_count_;
};

}  // namespace volren
