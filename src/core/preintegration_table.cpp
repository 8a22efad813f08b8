#include <volren/core/preintegration_table.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "parallel.h"

// Pre-integrated classification, Engel, Kraus & Ertl 2001, with the exact emission-absorption integral over a
// segment (thesis eq. 3.6) instead of the thesis's eq. 4.4/4.5 approximation.
//
// Along a segment of length D the scalar runs linearly from s_f to s_b, so t = D (s - s_f) / (s_b - s_f) and
//     optical depth   int_0^D tau dt       = D / |s_b - s_f| * int_{s_f}^{s_b} tau(s) ds,
//     colour          int_0^D c tau exp(-int_0^t tau) dt,
// with tau(s) = -ln(1 - alpha(s)) / opacity_unit_distance. The value axis is cut into cells at every table entry
// (cells_per_entry per entry interval) and at every control point of the transfer function, so that alpha and the
// colour are linear inside each cell; a segment from entry n_f to n_b crosses M = |n_b - n_f| + (control points
// between) cells, more where the adaptive bisection below refines. In a cell the optical depth is integrated
// exactly (closed form of int -ln(1 - alpha) for linear alpha); the colour in closed form for a linear colour and
// an extinction linear to first order (SegmentIntegrator::add); cells whose estimated error is too large are
// bisected. The cells are composited front to back. Against a 20000-step midpoint rule the entries agree to
// about 1e-7 (the float they are stored in), for optical depths up to hundreds.

namespace volren {

namespace {

constexpr std::size_t cells_per_entry = 1;
/// alpha == 1 means opaque. -ln(1 - alpha) is then infinite; a finite stand-in keeps every product (0 * tau,
/// tau * D) finite: an extinction of 1e30 per opacity_unit_distance makes any segment longer than 1e-28
/// opacity_unit_distance opaque to double precision (opacity exactly 1, like corrected_opacity's alpha == 1).
/// Alpha strictly below 1 gives at most -ln(2^-53) ~ 36.7, far below the cap.
constexpr double opaque_optical_thickness = 1e30;
/// Bisect a piece while its estimated colour error, T (1 - e^-d) |c_b - c_f| (beta^2 / 4 + curvature) (see
/// SegmentIntegrator::add), exceeds this. The estimate is pessimistic: measured errors stay below 1e-7.
constexpr double split_tolerance = 1e-6;
constexpr int max_split_level = 24;
/// Compositing stops once the transmittance is below this: what is left cannot show in a float result.
constexpr double negligible_transmittance = 1e-10;
/// The point extinction only shapes the antiderivative inside a cell (its integral there is exact): capped where
/// alpha reaches 1 so that the shape stays finite.
constexpr double max_shape_extinction = 64.0;

constexpr int segment_pieces = PreintegrationTable::segment_pieces;
/// Below this opacity a segment is composited whole (see PreintegrationTable::pieces).
constexpr double single_part_opacity = 0.03;

/// An entry fainter than this keeps no colour correction: its colour cannot show (and rgb / a would be noise).
constexpr float faint_opacity = 1e-6f;

double unit_clamp(double x) {
    return x > 0.0 ? std::min(x, 1.0) : 0.0;
}  // NaN -> 0

/// -ln(1 - alpha), with the cap for alpha == 1.
double optical_thickness(double alpha) {
    return alpha < 1.0 ? -std::log1p(-alpha) : opaque_optical_thickness;
}

/// The mean of -ln(1 - alpha) for alpha linear from a0 to a1 (both in [0,1]), exactly: with u = 1 - alpha,
/// the mean of -ln u over [u0, u1] is 1 - (u1 ln u1 - u0 ln u0) / (u1 - u0). For a narrow interval around its
/// centre c (half-width h, r = h / c <= 1/4) that quotient cancels, and the series
/// -ln c + sum over even k of r^k / (k (k + 1)) is used instead, with -ln c from log1p so small alphas keep
/// their digits.
double mean_optical_thickness(double a0, double a1) {
    const double lo = std::min(a0, a1), hi = std::max(a0, a1);
    const double alpha_centre = 0.5 * (lo + hi);
    if (alpha_centre >= 1.0) return opaque_optical_thickness;  // opaque over the whole interval
    const double centre = 1.0 - alpha_centre, half_width = 0.5 * (hi - lo);
    const double r = half_width / centre;
    if (r <= 0.25) {
        double sum = -std::log1p(-alpha_centre);
        const double r2 = r * r;
        double power = r2;
        for (int k = 2; k <= 64 && power > 0.0; k += 2) {
            const double term = power / (k * (k + 1.0));
            sum += term;
            if (term <= 1e-17 * sum) break;
            power *= r2;
        }
        return std::min(sum, opaque_optical_thickness);
    }
    const double u0 = 1.0 - hi, u1 = 1.0 - lo;
    auto u_log_u = [](double u) { return u > 0.0 ? u * std::log(u) : 0.0; };
    return std::min(1.0 - (u_log_u(u1) - u_log_u(u0)) / (u1 - u0), opaque_optical_thickness);
}

/// h(d) = (1 - e^-d (1 + d)) / d = int_0^1 x d e^(-d x) dx: the back colour's weight in a piece of optical
/// depth d with a constant extinction. Series for small d (cancellation), 1/d where e^-d underflows.
double back_colour_weight(double depth, double transmittance) {
    if (depth < 1e-2) {
        return depth * (0.5 - depth * (1.0 / 3.0 - depth * (1.0 / 8.0 - depth * (1.0 / 30.0 - depth / 144.0))));
    }
    if (depth > 700.0) return 1.0 / depth;
    return (1.0 - transmittance * (1.0 + depth)) / depth;
}

/// m(d) = (d - 2 + (d + 2) e^-d) / (2 d^2) = (d / 2) int_0^1 (x - x^2) e^(-d x) dx: the first-order change of
/// the back colour's weight per unit relative extinction slope beta (see SegmentIntegrator::add).
/// Series d/12 - d^2/24 + d^3/80 - d^4/360 + d^5/2016 for small d, 1/(2d) - 1/d^2 where e^-d underflows.
double slope_weight(double depth, double transmittance) {
    if (depth < 5e-2) {
        return depth *
               (1.0 / 12.0 - depth * (1.0 / 24.0 - depth * (1.0 / 80.0 - depth * (1.0 / 360.0 - depth / 2016.0))));
    }
    if (depth > 700.0) return 0.5 / depth - 1.0 / (depth * depth);
    return (depth - 2.0 + (depth + 2.0) * transmittance) / (2.0 * depth * depth);
}

/// A piece of the value axis, oriented along the segment: alpha, its optical thickness -ln(1 - alpha) and the
/// colour at the end the ray enters (front) and leaves (back); the exact mean thickness; the width in value.
struct Piece {
    double alpha_front, alpha_back;
    double thickness_front, thickness_back, thickness_mean;
    glm::dvec3 rgb_front, rgb_back;
    double width;
};

double max_abs(const glm::dvec3& v) {
    return std::max(std::abs(v.x), std::max(std::abs(v.y), std::abs(v.z)));
}

/// Front-to-back compositing of the pieces along one segment.
class SegmentIntegrator {
public:
    /// depth_per_thickness: optical depth of a piece per unit width x mean thickness, D / (|s_b - s_f| L).
    explicit SegmentIntegrator(double depth_per_thickness) : depth_per_thickness_(depth_per_thickness) {}

    bool done() const { return transmittance_ < negligible_transmittance; }

    // One piece of optical depth d, colour c(x) = c_f + (c_b - c_f) x linear in the fraction x crossed, and an
    // extinction modelled as linear, tau(x) = mean (1 + beta (x - 1/2)), beta = (tau_b - tau_f) / mean. With
    // lambda(x) = int_0^x tau the optical depth reached, int c tau e^-lambda = c_f (1 - e^-d) +
    // (c_b - c_f) (int_0^1 e^-lambda(x) dx - e^-d), and to first order in beta the mean transmittance is
    // (1 - e^-d) / d + beta m(d): the piece's colour is c_f (1 - e^-d) + (c_b - c_f) (h(d) + beta m(d)).
    // What is left (beta^2 and the extinction's curvature, both second order in the width) is estimated as
    // T (1 - e^-d) |c_b - c_f| (beta^2 / 4 + curvature), and the piece bisected while that is too large.
    void add(const Piece& piece, int level = 0) {
        if (done()) return;
        const double depth = depth_per_thickness_ * piece.width * piece.thickness_mean;
        if (!(depth > 0.0)) return;  // transparent piece: nothing to add (and no 0/0 below)
        double piece_opacity, piece_transmittance;
        if (depth < 0.5) {
            piece_opacity = -std::expm1(-depth);
            piece_transmittance = 1.0 - piece_opacity;
        } else {
            piece_transmittance = std::exp(-depth);
            piece_opacity = 1.0 - piece_transmittance;
        }
        const glm::dvec3 rgb_change = piece.rgb_back - piece.rgb_front;
        // The linear model's slope (at most 2 in size for a non-negative extinction; an end at alpha == 1 has
        // an infinite but integrable extinction, which the curvature term flags) and its curvature.
        const double mean = piece.thickness_mean;
        const double beta = std::clamp((piece.thickness_back - piece.thickness_front) / mean, -2.0, 2.0);
        const double trapezoid = 0.5 * (piece.thickness_front + piece.thickness_back);
        const double curvature = std::min(std::abs(trapezoid - mean) / mean, 1.0);
        const double error = transmittance_ * piece_opacity * max_abs(rgb_change) * (0.25 * beta * beta + curvature);
        if (level < max_split_level && error > split_tolerance) {
            // Bisect: alpha and the colour are linear in the value, the halves' mean thicknesses again exact.
            const double alpha_middle = 0.5 * (piece.alpha_front + piece.alpha_back);
            const double thickness_middle = optical_thickness(alpha_middle);
            const glm::dvec3 rgb_middle = 0.5 * (piece.rgb_front + piece.rgb_back);
            const double half = 0.5 * piece.width;
            add({piece.alpha_front, alpha_middle, piece.thickness_front, thickness_middle,
                 mean_optical_thickness(piece.alpha_front, alpha_middle), piece.rgb_front, rgb_middle, half},
                level + 1);
            add({alpha_middle, piece.alpha_back, thickness_middle, piece.thickness_back,
                 mean_optical_thickness(alpha_middle, piece.alpha_back), rgb_middle, piece.rgb_back, half},
                level + 1);
            return;
        }
        const double back_weight =
            back_colour_weight(depth, piece_transmittance) + beta * slope_weight(depth, piece_transmittance);
        const glm::dvec3 piece_rgb = piece.rgb_front * piece_opacity + rgb_change * back_weight;
        rgb_ += transmittance_ * glm::clamp(piece_rgb, 0.0, piece_opacity);
        transmittance_ *= piece_transmittance;
        depth_ += depth;
    }

    /// Associated colour and opacity: opacity from the summed depth (expm1 keeps tiny opacities), colour within
    /// [0, opacity] (it is mathematically, rounding aside).
    glm::dvec4 result() const {
        const double opacity = unit_clamp(-std::expm1(-depth_));
        return glm::dvec4(glm::clamp(rgb_, 0.0, opacity), opacity);
    }

private:
    double depth_per_thickness_;
    double transmittance_ = 1.0, depth_ = 0.0;
    glm::dvec3 rgb_{0.0};
};

/// The transfer function's alpha and colour at the ends of a cell [a, b] that no control point cuts, from the
/// linear piece that holds the cell (one-sided limits at a hard step, unlike evaluate()), clamped to [0,1].
struct CellEnds {
    double alpha_lo, alpha_hi;
    glm::dvec3 rgb_lo, rgb_hi;
};
CellEnds cell_ends(const std::vector<TransferFunctionPoint>& points, double a, double b) {
    const double middle = 0.5 * (a + b);
    auto constant = [](const TransferFunctionPoint& p) {
        const glm::dvec3 rgb = glm::clamp(p.rgb, 0.0, 1.0);
        return CellEnds{unit_clamp(p.alpha), unit_clamp(p.alpha), rgb, rgb};
    };
    if (middle < points.front().value) return constant(points.front());
    if (middle >= points.back().value) return constant(points.back());
    const auto upper = std::upper_bound(points.begin(), points.end(), middle,
                                        [](double v, const TransferFunctionPoint& p) { return v < p.value; });
    const TransferFunctionPoint& hi = *upper;
    const TransferFunctionPoint& lo = *(upper - 1);
    const double width = hi.value - lo.value;
    auto at = [&](double x) {
        const double t = std::clamp((x - lo.value) / width, 0.0, 1.0);
        return std::pair{lo.alpha + (hi.alpha - lo.alpha) * t, lo.rgb + (hi.rgb - lo.rgb) * t};
    };
    const auto [alpha_a, rgb_a] = at(a);
    const auto [alpha_b, rgb_b] = at(b);
    return {unit_clamp(alpha_a), unit_clamp(alpha_b), glm::clamp(rgb_a, 0.0, 1.0), glm::clamp(rgb_b, 0.0, 1.0)};
}

/// The piecewise-linear alpha is zero at x, decided from the control points (no interpolation arithmetic):
/// beyond the ends it is the end point's alpha, strictly inside a piece both of the piece's points must be zero,
/// at a control point that point (the caller checks every control point in its interval).
bool alpha_zero_at(const std::vector<TransferFunctionPoint>& points, double x) {
    if (x < points.front().value) return points.front().alpha <= 0.0;
    if (x > points.back().value) return points.back().alpha <= 0.0;
    const auto upper = std::upper_bound(points.begin(), points.end(), x,
                                        [](double v, const TransferFunctionPoint& p) { return v < p.value; });
    if (upper == points.end()) return points.back().alpha <= 0.0;
    const TransferFunctionPoint& lo = *(upper - 1);
    if (lo.value == x) return lo.alpha <= 0.0;
    return lo.alpha <= 0.0 && upper->alpha <= 0.0;
}

/// Alpha is identically zero over [a, b], one-sided limits at its ends included: zero at a, at b, and at every
/// control point in [a, b] (a piecewise-linear, non-negative function zero there is zero everywhere between).
bool alpha_zero_over(const std::vector<TransferFunctionPoint>& points, double a, double b) {
    if (points.empty()) return true;
    const auto first = std::lower_bound(points.begin(), points.end(), a,
                                        [](const TransferFunctionPoint& p, double v) { return p.value < v; });
    for (auto p = first; p != points.end() && p->value <= b; ++p)
        if (!(p->alpha <= 0.0)) return false;
    return alpha_zero_at(points, a) && alpha_zero_at(points, b);
}

}  // namespace

PreintegrationTable::PreintegrationTable(const TransferFunction1D& function, double value_min, double value_max,
                                         double step_world, std::size_t resolution)
    : resolution_(resolution), value_min_(value_min), value_max_(value_max), step_world_(step_world) {
    assert(resolution >= 2);
    if (!(value_max > value_min)) value_max_ = value_min + 1.0;
    index_scale_ = static_cast<float>(static_cast<double>(resolution - 1) / (value_max_ - value_min_));
    const std::vector<TransferFunctionPoint>& points = function.points;
    const double unit_distance = function.opacity_unit_distance;
    entries_.assign(resolution * resolution, glm::vec4(0.0f));

    // Zero-opacity entry intervals, decided from the control points, and their prefix count.
    transparent_entry_.resize(resolution - 1);
    transparent_prefix_.assign(resolution, 0);
    for (std::size_t n = 0; n + 1 < resolution; ++n) {
        transparent_entry_[n] = alpha_zero_over(points, entry_value(n), entry_value(n + 1)) ? 1 : 0;
        transparent_prefix_[n + 1] = transparent_prefix_[n] + transparent_entry_[n];
    }
    if (points.empty() || !(step_world > 0.0)) {  // nothing to integrate: every segment is transparent
        nodes_.assign(integral_intervals + 1, IntegralNode{});
        correction_.assign(resolution * resolution, glm::vec3(0.0f));
        return;
    }

    // Cut the value axis into cells: cells_per_entry per entry interval, and at every control point inside one.
    std::vector<double> cuts;
    std::vector<std::size_t> entry_cut(resolution);
    for (std::size_t n = 0; n < resolution; ++n) {
        const double lo = entry_value(n);
        entry_cut[n] = cuts.size();
        cuts.push_back(lo);
        if (n + 1 == resolution) break;
        const double hi = entry_value(n + 1);
        const std::size_t first_inner = cuts.size();
        for (std::size_t part = 1; part < cells_per_entry; ++part)
            cuts.push_back(lo + (hi - lo) * static_cast<double>(part) / static_cast<double>(cells_per_entry));
        for (const TransferFunctionPoint& p : points)
            if (p.value > lo && p.value < hi) cuts.push_back(p.value);
        std::sort(cuts.begin() + static_cast<std::ptrdiff_t>(first_inner), cuts.end());
        cuts.erase(std::unique(cuts.begin() + static_cast<std::ptrdiff_t>(first_inner), cuts.end()), cuts.end());
    }
    // Per cell: alpha, -ln(1 - alpha) and the colour at both ends, the exact mean of -ln(1 - alpha), the width.
    struct Cell {
        CellEnds ends;
        double thickness_lo, thickness_hi, thickness_mean, width;
    };
    std::vector<Cell> cells(cuts.size() - 1);
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
        Cell& cell = cells[c];
        cell.ends = cell_ends(points, cuts[c], cuts[c + 1]);
        cell.thickness_lo = optical_thickness(cell.ends.alpha_lo);
        cell.thickness_hi = optical_thickness(cell.ends.alpha_hi);
        cell.thickness_mean = mean_optical_thickness(cell.ends.alpha_lo, cell.ends.alpha_hi);
        cell.width = cuts[c + 1] - cuts[c];
    }

    detail::parallel_for(std::size_t(0), resolution, std::size_t(1), [&](std::size_t first_row, std::size_t end_row) {
        for (std::size_t back = first_row; back != end_row; ++back)
            for (std::size_t front = 0; front < resolution; ++front) {
                glm::dvec4 rgba;
                if (front == back) {
                    // Constant scalar: the closed form c (1 - e^(-tau D)), 1 - e^(-tau D), no 0/0 quotient.
                    const glm::dvec4 tf = function.evaluate(entry_value(front));
                    const double depth = optical_thickness(unit_clamp(tf.a)) * (step_world / unit_distance);
                    const double opacity = unit_clamp(-std::expm1(-depth));
                    rgba = glm::dvec4(glm::clamp(glm::dvec3(tf), 0.0, 1.0) * opacity, opacity);
                } else {
                    const std::size_t cut_front = entry_cut[front], cut_back = entry_cut[back];
                    const double value_span = std::abs(cuts[cut_back] - cuts[cut_front]);
                    SegmentIntegrator integrator(step_world / (value_span * unit_distance));
                    if (cut_back > cut_front) {
                        for (std::size_t c = cut_front; c < cut_back && !integrator.done(); ++c) {
                            const Cell& cell = cells[c];
                            integrator.add({cell.ends.alpha_lo, cell.ends.alpha_hi, cell.thickness_lo,
                                            cell.thickness_hi, cell.thickness_mean, cell.ends.rgb_lo, cell.ends.rgb_hi,
                                            cell.width});
                        }
                    } else {
                        for (std::size_t c = cut_front; c > cut_back && !integrator.done(); --c) {
                            const Cell& cell = cells[c - 1];
                            integrator.add({cell.ends.alpha_hi, cell.ends.alpha_lo, cell.thickness_hi,
                                            cell.thickness_lo, cell.thickness_mean, cell.ends.rgb_hi, cell.ends.rgb_lo,
                                            cell.width});
                        }
                    }
                    rgba = integrator.result();
                }
                entries_[back * resolution + front] = glm::vec4(rgba);
            }
    });
    build_integrals(points);
    depth_per_extinction_ = step_world / unit_distance;
    // The self-attenuation correction of the mean colour at each entry: the exact entry's mean colour minus that of
    // the estimate segment() makes from the antiderivatives (pieces(); 0 where the entry is too faint for its
    // colour to matter),
    // divided by the entries the segment spans, back - front. The correction vanishes with the segment's extent
    // (a constant scalar has no self-attenuation to correct) and to first order grows with it, so this quotient is
    // smooth across the diagonal where the correction itself changes sign; segment() multiplies it back.
    correction_.assign(resolution * resolution, glm::vec3(0.0f));
    const double nodes_per_entry = static_cast<double>(integral_intervals) / static_cast<double>(resolution - 1);
    detail::parallel_for(std::size_t(0), resolution, std::size_t(1), [&](std::size_t first_row, std::size_t end_row) {
        for (std::size_t back = first_row; back != end_row; ++back)
            for (std::size_t front = 0; front < resolution; ++front) {
                const glm::vec4& exact = entries_[back * resolution + front];
                if (front == back || !(exact.a > faint_opacity)) continue;
                const glm::dvec4 estimate =
                    pieces(front * nodes_per_entry, back * nodes_per_entry, depth_per_extinction_);
                const glm::dvec3 estimate_colour =
                    estimate.a > 0.0 ? glm::dvec3(estimate) / estimate.a : glm::dvec3(0.0);
                const double entries_spanned = static_cast<double>(back) - static_cast<double>(front);
                correction_[back * resolution + front] =
                    glm::vec3((glm::dvec3(exact) / double(exact.a) - estimate_colour) / entries_spanned);
            }
    });
    // On the diagonal, the quotient's limit: the mean of its neighbours across and along it.
    for (std::size_t n = 0; n < resolution; ++n) {
        glm::dvec3 sum(0.0);
        int count = 0;
        auto add = [&](std::size_t front, std::size_t back) {
            sum += glm::dvec3(correction_[back * resolution + front]);
            ++count;
        };
        if (n + 1 < resolution) add(n, n + 1), add(n + 1, n);
        if (n > 0) add(n, n - 1), add(n - 1, n);
        correction_[n * resolution + n] = glm::vec3(sum / static_cast<double>(count));
    }
}

void PreintegrationTable::build_integrals(const std::vector<TransferFunctionPoint>& points) {
    // Fine cells between the nodes, cut again at every control point so that alpha and the colour are linear in
    // each piece; per piece the extinction's integral is exact (mean_optical_thickness) and the colour's weight
    // is its extinction-weighted mean by 8-point Gauss-Legendre quadrature (a ratio, so the log singularity of an
    // end at alpha = 1 costs the mean colour little and the extinction nothing).
    static constexpr double gauss_x[8] = {0.0198550717512319, 0.1016667612931866, 0.2372337950418355,
                                          0.4082826787521751, 0.5917173212478249, 0.7627662049581645,
                                          0.8983332387068134, 0.9801449282487681};
    static constexpr double gauss_w[8] = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436,
                                          0.1813418916891810, 0.1813418916891810, 0.1568533229389436,
                                          0.1111905172266872, 0.0506142681451881};
    nodes_.assign(integral_intervals + 1, IntegralNode{});
    if (points.empty()) return;
    const double range = value_max_ - value_min_;
    auto value_at_node = [&](std::size_t n) {
        return value_min_ + range * static_cast<double>(n) / static_cast<double>(integral_intervals);
    };
    IntegralNode sum;
    std::vector<double> cuts;
    for (std::size_t n = 0; n < integral_intervals; ++n) {
        const double lo = value_at_node(n), hi = value_at_node(n + 1);
        cuts.assign({lo});
        for (const TransferFunctionPoint& p : points)
            if (p.value > lo && p.value < hi) cuts.push_back(p.value);
        cuts.push_back(hi);
        for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
            const double width = (cuts[c + 1] - cuts[c]) / range;
            if (!(width > 0.0)) continue;
            const CellEnds ends = cell_ends(points, cuts[c], cuts[c + 1]);
            if (ends.alpha_lo >= 1.0 && ends.alpha_hi >= 1.0) {
                sum.opaque += width;
                sum.opaque_colour += width * 0.5 * (ends.rgb_lo + ends.rgb_hi);
                continue;
            }
            const double extinction = width * mean_optical_thickness(ends.alpha_lo, ends.alpha_hi);
            if (!(extinction > 0.0)) continue;
            glm::dvec3 weighted(0.0);
            double weight = 0.0;
            for (int g = 0; g < 8; ++g) {
                const double x = gauss_x[g];
                const double tau = optical_thickness(ends.alpha_lo + (ends.alpha_hi - ends.alpha_lo) * x);
                weighted += gauss_w[g] * tau * (ends.rgb_lo + (ends.rgb_hi - ends.rgb_lo) * x);
                weight += gauss_w[g] * tau;
            }
            sum.extinction += extinction;
            if (weight > 0.0) sum.colour_extinction += extinction * (weighted / weight);
        }
        nodes_[n + 1] = sum;
    }
    // The point extinction and colour x extinction at each node give the shape of the antiderivatives inside the
    // cell after it: with the integrand linear from p0 to p1 across the cell, the share of the cell's integral
    // reached at fraction t is t + r (t^2 - t), r = (p1 - p0) / (p0 + p1) in [-1, 1] (0 where both are 0).
    std::vector<glm::dvec4> point(integral_intervals + 1);
    for (std::size_t n = 0; n <= integral_intervals; ++n) {
        const double value = value_at_node(n);
        const CellEnds ends = n < integral_intervals ? cell_ends(points, value, value_at_node(n + 1))
                                                     : cell_ends(points, value_at_node(n - 1), value);
        const double alpha = n < integral_intervals ? ends.alpha_lo : ends.alpha_hi;
        const glm::dvec3 rgb = n < integral_intervals ? ends.rgb_lo : ends.rgb_hi;
        const double tau = std::min(optical_thickness(alpha), max_shape_extinction);
        point[n] = glm::dvec4(tau, rgb * tau);
    }
    for (std::size_t n = 0; n < integral_intervals; ++n)
        for (int c = 0; c < 4; ++c) {
            const double sum = point[n][c] + point[n + 1][c];
            nodes_[n].shape[c] = sum > 0.0 ? (point[n + 1][c] - point[n][c]) / sum : 0.0;
        }
}

PreintegrationTable::Position PreintegrationTable::position(double node) const {
    // Inside a cell each antiderivative follows the shape of its integrand's values at the cell's nodes (linear
    // between them), scaled to the cell's exact integral: exact at the nodes, the point values' slope inside.
    Position p;
    p.node = node;
    p.cell = std::min(static_cast<std::size_t>(node), integral_intervals - 1);
    const double t = node - static_cast<double>(p.cell);
    const IntegralNode &a = nodes_[p.cell], &b = nodes_[p.cell + 1];
    const glm::dvec4 a_integral(a.extinction, a.colour_extinction), b_integral(b.extinction, b.colour_extinction);
    p.integral = a_integral + (b_integral - a_integral) * (t + a.shape * (t * t - t));
    p.opaque = glm::dvec4(a.opaque, a.opaque_colour) +
               (glm::dvec4(b.opaque, b.opaque_colour) - glm::dvec4(a.opaque, a.opaque_colour)) * t;
    return p;
}

PreintegrationTable::SegmentMeans PreintegrationTable::between(const Position& p, const Position& q) const {
    const Position& lo = p.node <= q.node ? p : q;
    const Position& hi = p.node <= q.node ? q : p;
    glm::dvec4 integral, opaque;  // (extinction, colour x extinction) per node width; opaque (width, colour x width)
    if (lo.cell == hi.cell) {
        // One cell: the mean slope of the shape over [t_lo, t_hi], 1 + r (t_lo + t_hi - 1), no quotient of
        // differences (t_lo == t_hi is the point's).
        const IntegralNode &a = nodes_[lo.cell], &b = nodes_[lo.cell + 1];
        const double t_sum = (lo.node - static_cast<double>(lo.cell)) + (hi.node - static_cast<double>(lo.cell));
        integral = (glm::dvec4(b.extinction, b.colour_extinction) - glm::dvec4(a.extinction, a.colour_extinction)) *
                   (1.0 + a.shape * (t_sum - 1.0));
        opaque = glm::dvec4(b.opaque, b.opaque_colour) - glm::dvec4(a.opaque, a.opaque_colour);
    } else {
        integral = (hi.integral - lo.integral) / (hi.node - lo.node);
        opaque = hi.opaque - lo.opaque;
    }
    if (opaque.x > 0.0)
        return {glm::dvec3(opaque.y, opaque.z, opaque.w) / opaque.x, std::numeric_limits<double>::infinity(), true};
    if (!(integral.x > 0.0)) return {glm::dvec3(0.0), 0.0, false};
    // In normalised value units: a node is 1 / integral_intervals wide.
    return {glm::dvec3(integral.y, integral.z, integral.w) / integral.x,
            integral.x * static_cast<double>(integral_intervals), false};
}

glm::vec4 PreintegrationTable::segment(float front, float back, float length_fraction) const {
    if (!(length_fraction > 0.0f)) return glm::vec4(0.0f);  // a segment of length 0 contributes nothing
    const double to_node = static_cast<double>(integral_intervals) / (value_max_ - value_min_);
    auto node_of = [&](float value) {
        return std::fmin(std::fmax((static_cast<double>(value) - value_min_) * to_node, 0.0),
                         static_cast<double>(integral_intervals));
    };
    const glm::dvec4 estimate =
        pieces(node_of(front), node_of(back), depth_per_extinction_ * static_cast<double>(length_fraction));
    const double opacity = estimate.a;
    if (!(opacity > 0.0)) return glm::vec4(0.0f);
    // The correction, bilinear between the entries around (front, back).
    auto entry_position = [&](float value) {
        const double p = (static_cast<double>(value) - value_min_) * static_cast<double>(index_scale_);
        const double clamped = std::fmin(std::fmax(p, 0.0), static_cast<double>(resolution_ - 1));
        const std::size_t base = std::min(static_cast<std::size_t>(clamped), resolution_ - 2);
        return std::pair{base, clamped - static_cast<double>(base)};
    };
    const auto [f0, tf] = entry_position(front);
    const auto [b0, tb] = entry_position(back);
    auto at = [&](std::size_t f, std::size_t b) { return glm::dvec3(correction_[b * resolution_ + f]); };
    const double entries_spanned = (static_cast<double>(back) - static_cast<double>(front)) * index_scale_;
    const glm::dvec3 correction = entries_spanned * ((at(f0, b0) * (1.0 - tf) + at(f0 + 1, b0) * tf) * (1.0 - tb) +
                                                     (at(f0, b0 + 1) * (1.0 - tf) + at(f0 + 1, b0 + 1) * tf) * tb);
    const glm::dvec3 colour = glm::clamp(glm::dvec3(estimate) / opacity + correction, 0.0, 1.0) * opacity;
    return glm::vec4(glm::vec3(colour), static_cast<float>(opacity));
}

glm::dvec4 PreintegrationTable::pieces(double node_front, double node_back, double depth_per_extinction) const {
    // The segment in segment_pieces equal parts (the scalar is linear along it), each with its exact opacity and
    // its extinction-weighted mean colour, composited front to back: the order of colours inside the segment (its
    // self-attenuation) is kept between the parts, and inside each to first order in the part's optical depth.
    // The antiderivatives are evaluated once per part boundary; a transparent segment stops after its two ends.
    Position boundary[segment_pieces + 1];
    boundary[0] = position(node_front);
    boundary[segment_pieces] = position(node_back);
    const SegmentMeans whole = between(boundary[0], boundary[segment_pieces]);
    if (!whole.opaque && !(whole.extinction > 0.0)) return glm::dvec4(0.0);
    // A faint segment needs no parts: self-attenuation reweights its colours by at most its own opacity a, so
    // taking them unattenuated errs by at most a^2 times their spread (9e-4 at single_part_opacity).
    if (!whole.opaque) {
        const double opacity = -std::expm1(-whole.extinction * depth_per_extinction);
        if (opacity < single_part_opacity) return glm::dvec4(whole.colour * opacity, opacity);
    }
    const double step = (node_back - node_front) / segment_pieces;
    for (int piece = 1; piece < segment_pieces; ++piece)
        boundary[piece] = position(node_front + step * piece);
    // The opacity accumulates as a += (1 - a) o (not 1 - transmittance, which would lose a faint segment's digits).
    glm::dvec3 rgb(0.0);
    double opacity = 0.0;
    for (int piece = 0; piece < segment_pieces && opacity < 1.0; ++piece) {
        const SegmentMeans part = between(boundary[piece], boundary[piece + 1]);
        const double part_opacity =
            part.opaque ? 1.0 : -std::expm1(-part.extinction * depth_per_extinction / segment_pieces);
        rgb += (1.0 - opacity) * part_opacity * part.colour;
        opacity += (1.0 - opacity) * part_opacity;
    }
    return glm::dvec4(rgb, opacity);
}

std::size_t PreintegrationTable::index_of(float value) const {
    // Nearest entry; fmax/fmin rather than clamp so that even a NaN (a contract violation) stays inside.
    const double position = (static_cast<double>(value) - value_min_) * static_cast<double>(index_scale_) + 0.5;
    return static_cast<std::size_t>(std::fmin(std::fmax(position, 0.0), static_cast<double>(resolution_ - 1)));
}

const glm::vec4& PreintegrationTable::lookup(float front, float back) const {
    return entries_[index_of(back) * resolution_ + index_of(front)];
}

const glm::vec4& PreintegrationTable::entry(std::size_t front_index, std::size_t back_index) const {
    assert(front_index < resolution_ && back_index < resolution_);
    return entries_[back_index * resolution_ + front_index];
}

double PreintegrationTable::entry_value(std::size_t n) const {
    return value_min_ + (value_max_ - value_min_) * static_cast<double>(n) / static_cast<double>(resolution_ - 1);
}

bool PreintegrationTable::transparent_over(float value_lo, float value_hi) const {
    // The entries lookup() maps [value_lo, value_hi] to, one more on each side; every interval between them must
    // have zero alpha, so that any segment with both ends there integrates to exactly 0.
    std::size_t first = index_of(std::min(value_lo, value_hi)), last = index_of(std::max(value_lo, value_hi));
    first = first > 0 ? first - 1 : 0;
    last = std::min(last + 1, resolution_ - 1);
    return transparent_prefix_[last] - transparent_prefix_[first] == last - first;
}

}  // namespace volren
