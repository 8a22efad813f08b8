#include <volren/core/transfer_function_2d.h>

#include <volren/core/transfer_function.h>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace volren {

namespace {

// Clamps to [0,1], NaN to 0, so that nothing non-finite leaves evaluate().
double unit_clamp(double x) {
    return x > 0.0 ? std::min(x, 1.0) : 0.0;
}

// (x - lo) / (hi - lo) for hi > lo without overflow: differences of huge finite values are taken at half scale.
double fraction(double x, double lo, double hi) {
    const double numerator = x - lo, denominator = hi - lo;
    if (std::isfinite(numerator) && std::isfinite(denominator)) return numerator / denominator;
    return (0.5 * x - 0.5 * lo) / (0.5 * hi - 0.5 * lo);
}

// Accumulates several opacities by Levoy 1988, eq. 4.2: alpha = 1 - prod(1 - alpha_n), with the colour as the
// alpha-weighted mean of the members' colours (0 when no member is opaque at all).
class OpacityUnion {
public:
    void add(const glm::dvec3& rgb, double alpha) {
        alpha = unit_clamp(alpha);
        if (alpha == 0.0) return;
        transparency_ *= 1.0 - alpha;
        weighted_rgb_ += alpha * glm::clamp(rgb, 0.0, 1.0);
        alpha_sum_ += alpha;
    }
    glm::dvec4 result() const {
        if (alpha_sum_ == 0.0) return glm::dvec4(0.0);
        return glm::dvec4(glm::clamp(weighted_rgb_ / alpha_sum_, 0.0, 1.0), unit_clamp(1.0 - transparency_));
    }

private:
    double transparency_ = 1.0;
    double alpha_sum_ = 0.0;
    glm::dvec3 weighted_rgb_{0.0};
};

// Levoy 1988, eq. 4.1 (isovalue contour opacity): a_v at f == f_v, falling linearly to 0 at |f_v - f| equal to
// r |grad f|, the distance (in value) that a surface of thickness r spans at this gradient.
double isovalue_opacity(const IsovalueSurface& surface, double value, double gradient_magnitude) {
    const double distance = std::abs(surface.value - value);
    if (!std::isfinite(distance)) return 0.0;  // the difference of two huge values overflowed: far off
    const double reach = std::max(surface.width, 0.0) * gradient_magnitude;
    // A zero gradient (or a reach that underflowed to 0) keeps only the isovalue itself, without a 0/0.
    if (!(reach > 0.0)) return distance == 0.0 ? unit_clamp(surface.alpha) : 0.0;
    if (distance > reach) return 0.0;
    return unit_clamp(surface.alpha) * (1.0 - distance / reach);  // reach == inf gives a_v
}

glm::dvec4 evaluate_contours(const IsovalueContours& contours, double value, double gradient_magnitude) {
    OpacityUnion result;
    for (const IsovalueSurface& surface : contours.surfaces)
        result.add(surface.rgb, isovalue_opacity(surface, value, gradient_magnitude));
    return result.result();
}

// Levoy 1988, eq. 4.3 (region boundary surfaces): between consecutive materials f_vn <= f <= f_vn+1, the opacity
// interpolated linearly in the value, times the gradient magnitude normalised by the volume's largest one.
//
// Normalisation choice: |grad f| / max |grad f| clamped to [0,1]; a max_gradient_magnitude <= 0 (or NaN) means a
// volume without any gradient, and the normalised magnitude is then taken as 0 (everything transparent), which is
// what the ratio's limit gives for such a volume, whose every gradient is 0.
glm::dvec4 evaluate_regions(const RegionBoundaries& regions, double value, double gradient_magnitude,
                            double max_gradient_magnitude) {
    const std::vector<RegionMaterial>& materials = regions.materials;
    if (materials.empty() || value < materials.front().value || value > materials.back().value) return glm::dvec4(0.0);
    const double normalised_gradient =
        max_gradient_magnitude > 0.0 ? unit_clamp(gradient_magnitude / max_gradient_magnitude) : 0.0;
    // The first material above the value; at a material's value the next interval starts (both give the same).
    auto upper = std::upper_bound(materials.begin(), materials.end(), value,
                                  [](double v, const RegionMaterial& m) { return v < m.value; });
    if (upper == materials.end()) --upper;  // value == last value
    const RegionMaterial& hi = *upper;
    const RegionMaterial& lo = upper == materials.begin() ? *upper : *(upper - 1);
    const double t = hi.value > lo.value ? std::clamp(fraction(value, lo.value, hi.value), 0.0, 1.0) : 1.0;
    const double alpha = unit_clamp(lo.alpha) * (1.0 - t) + unit_clamp(hi.alpha) * t;
    const glm::dvec3 rgb = glm::clamp(lo.rgb, 0.0, 1.0) * (1.0 - t) + glm::clamp(hi.rgb, 0.0, 1.0) * t;
    return glm::dvec4(glm::clamp(rgb, 0.0, 1.0), unit_clamp(alpha * normalised_gradient));
}

// Kniss-style widgets: a rectangle over value x gradient magnitude, or a triangle whose apex sits on the lowest
// gradient magnitude and whose base spans the value interval at the highest.
bool widget_contains(const Widget2D& widget, double value, double gradient_magnitude) {
    const double v0 = std::min(widget.value_range.x, widget.value_range.y);
    const double v1 = std::max(widget.value_range.x, widget.value_range.y);
    const double g0 = std::min(widget.gradient_range.x, widget.gradient_range.y);
    const double g1 = std::max(widget.gradient_range.x, widget.gradient_range.y);
    if (!(gradient_magnitude >= g0 && gradient_magnitude <= g1)) return false;
    if (!(value >= v0 && value <= v1)) return false;
    if (widget.shape == Widget2D::Shape::rectangle || g1 == g0) return true;  // a flat triangle is its base row
    const double middle = 0.5 * v0 + 0.5 * v1, half_width = 0.5 * v1 - 0.5 * v0;
    return std::abs(value - middle) <= half_width * fraction(gradient_magnitude, g0, g1);
}

glm::dvec4 evaluate_widgets(const Widgets2D& widgets, double value, double gradient_magnitude) {
    OpacityUnion result;
    for (const Widget2D& widget : widgets.widgets)
        if (widget_contains(widget, value, gradient_magnitude)) result.add(widget.rgb, widget.alpha);
    return result.result();
}

}  // namespace

glm::dvec4 evaluate(const TransferFunction2D& function, double value, double gradient_magnitude,
                    double max_gradient_magnitude) {
    if (!std::isfinite(value) || !std::isfinite(gradient_magnitude)) return glm::dvec4(0.0);
    gradient_magnitude = std::abs(gradient_magnitude);
    struct Visitor {
        double value, gradient_magnitude, max_gradient_magnitude;
        glm::dvec4 operator()(const IsovalueContours& c) const {
            return evaluate_contours(c, value, gradient_magnitude);
        }
        glm::dvec4 operator()(const RegionBoundaries& r) const {
            return evaluate_regions(r, value, gradient_magnitude, max_gradient_magnitude);
        }
        glm::dvec4 operator()(const Widgets2D& w) const { return evaluate_widgets(w, value, gradient_magnitude); }
    };
    return std::visit(Visitor{value, gradient_magnitude, max_gradient_magnitude}, function);
}

ClassificationTable2D::ClassificationTable2D(const TransferFunction2D& function, double value_min, double value_max,
                                             double gradient_max, double step_world, double opacity_unit_distance,
                                             std::size_t value_entries, std::size_t gradient_entries)
    : value_entries_(value_entries),
      gradient_entries_(gradient_entries),
      value_max_(value_max),
      gradient_max_(gradient_max) {
    assert(value_entries >= 2 && gradient_entries >= 2);
    if (!(value_max > value_min)) value_max_ = value_min + 1.0;
    if (!(gradient_max > 0.0)) gradient_max_ = 1.0;
    const double value_width = value_max_ - value_min;
    value_min_ = static_cast<float>(value_min);
    value_scale_ = static_cast<float>(static_cast<double>(value_entries - 1) / value_width);
    gradient_scale_ = static_cast<float>(static_cast<double>(gradient_entries - 1) / gradient_max_);
    value_last_ = static_cast<float>(value_entries - 1);
    gradient_last_ = static_cast<float>(gradient_entries - 1);

    // Sample the function at the entry positions, like the 1D ClassificationTable; the table's gradient axis ends
    // at the volume's largest gradient magnitude, which is what region boundaries normalise by.
    entries_.resize(value_entries * gradient_entries);
    for (std::size_t m = 0; m < gradient_entries; ++m) {
        const double gradient = gradient_max_ * static_cast<double>(m) / static_cast<double>(gradient_entries - 1);
        for (std::size_t n = 0; n < value_entries; ++n) {
            const double value =
                value_min + value_width * static_cast<double>(n) / static_cast<double>(value_entries - 1);
            const glm::dvec4 rgba = evaluate(function, value, gradient, gradient_max_);
            const double alpha = corrected_opacity(rgba.a, step_world, opacity_unit_distance);
            entries_[m * value_entries + n] = glm::vec4(glm::clamp(glm::dvec3(rgba), 0.0, 1.0), alpha);
        }
    }

    // Summed-area table of the entries with a non-zero (stored) opacity: opaque_count_[(m) * (V + 1) + n] counts
    // those with value index < n and gradient index < m.
    const std::size_t stride = value_entries + 1;
    opaque_count_.assign(stride * (gradient_entries + 1), 0);
    for (std::size_t m = 0; m < gradient_entries; ++m)
        for (std::size_t n = 0; n < value_entries; ++n) {
            const std::uint32_t opaque = entries_[m * value_entries + n].a > 0.0f ? 1 : 0;
            opaque_count_[(m + 1) * stride + n + 1] = opaque + opaque_count_[m * stride + n + 1] +
                                                      opaque_count_[(m + 1) * stride + n] -
                                                      opaque_count_[m * stride + n];
        }
}

std::size_t ClassificationTable2D::value_index(float value) const {
    // fmax/fmin rather than clamp: a NaN (a contract violation) still lands on entry 0, not outside the table.
    const float position = std::fmin(std::fmax((value - value_min_) * value_scale_ + 0.5f, 0.0f), value_last_);
    return static_cast<std::size_t>(position);
}

std::size_t ClassificationTable2D::gradient_index(float gradient_magnitude) const {
    const float position = std::fmin(std::fmax(gradient_magnitude * gradient_scale_ + 0.5f, 0.0f), gradient_last_);
    return static_cast<std::size_t>(position);
}

const glm::vec4& ClassificationTable2D::lookup(float value, float gradient_magnitude) const {
    return entries_[gradient_index(gradient_magnitude) * value_entries_ + value_index(value)];
}

bool ClassificationTable2D::transparent_over(float value_lo, float value_hi, float gradient_lo,
                                             float gradient_hi) const {
    // The entries lookup() can reach from the box, widened by one entry on every side (conservative).
    std::size_t n0 = value_index(std::min(value_lo, value_hi)), n1 = value_index(std::max(value_lo, value_hi));
    std::size_t m0 = gradient_index(std::min(gradient_lo, gradient_hi));
    std::size_t m1 = gradient_index(std::max(gradient_lo, gradient_hi));
    n0 = n0 > 0 ? n0 - 1 : 0;
    m0 = m0 > 0 ? m0 - 1 : 0;
    n1 = std::min(n1 + 1, value_entries_ - 1);
    m1 = std::min(m1 + 1, gradient_entries_ - 1);
    // Opaque entries in [n0, n1] x [m0, m1] from four corners of the summed-area table.
    const std::size_t stride = value_entries_ + 1;
    const std::uint32_t count = opaque_count_[(m1 + 1) * stride + n1 + 1] - opaque_count_[m0 * stride + n1 + 1] -
                                opaque_count_[(m1 + 1) * stride + n0] + opaque_count_[m0 * stride + n0];
    return count == 0;
}

std::size_t ClassificationTable2D::value_entries() const {
    return value_entries_;
}
std::size_t ClassificationTable2D::gradient_entries() const {
    return gradient_entries_;
}
double ClassificationTable2D::value_min() const {
    return value_min_;
}
double ClassificationTable2D::value_max() const {
    return value_max_;
}
double ClassificationTable2D::gradient_max() const {
    return gradient_max_;
}

}  // namespace volren
