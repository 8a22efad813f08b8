#include "transfer_function_editor.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include <imgui.h>

namespace volren::viewer {

namespace {

constexpr float canvas_height = 150.0f;
constexpr float point_radius = 5.0f;

ImU32 colour(const glm::dvec3& rgb, double alpha = 1.0) {
    return ImGui::ColorConvertFloat4ToU32(ImVec4(float(rgb.r), float(rgb.g), float(rgb.b), float(alpha)));
}

// Maps between data (value, y in [0,1]) and the canvas rectangle.
struct Canvas {
    ImVec2 origin, size;
    double value_min, value_max;
    float x(double value) const { return origin.x + float((value - value_min) / (value_max - value_min)) * size.x; }
    float y(double unit) const { return origin.y + size.y - float(unit) * size.y; }
    double value(float px) const { return value_min + double(px - origin.x) / size.x * (value_max - value_min); }
    double unit(float py) const { return std::clamp(double(origin.y + size.y - py) / size.y, 0.0, 1.0); }
};

// A canvas with the value histogram, bar height log(1 + count) / log(1 + peak), behind everything.
Canvas begin_canvas(const char* id, const Histograms& h, double value_min, double value_max) {
    Canvas canvas{ImGui::GetCursorScreenPos(),
                  ImVec2(std::max(ImGui::GetContentRegionAvail().x, 100.0f), canvas_height), value_min, value_max};
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(canvas.origin, ImVec2(canvas.origin.x + canvas.size.x, canvas.origin.y + canvas.size.y),
                        IM_COL32(25, 25, 30, 255));
    const double log_peak = std::log1p(double(h.value_peak));
    for (int bin = 0; bin < h.value_bins; ++bin) {
        const double v0 = h.value_min + (h.value_max - h.value_min) * bin / h.value_bins;
        const double v1 = h.value_min + (h.value_max - h.value_min) * (bin + 1) / h.value_bins;
        const double height = std::log1p(double(h.value[bin])) / log_peak;
        draw->AddRectFilled(ImVec2(canvas.x(v0), canvas.y(height)), ImVec2(canvas.x(v1), canvas.y(0.0)),
                            IM_COL32(90, 90, 100, 255));
    }
    ImGui::InvisibleButton(id, canvas.size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
    return canvas;
}

glm::dvec3 edit_rgb(const char* label, glm::dvec3 rgb, bool& changed) {
    float c[3] = {float(rgb.r), float(rgb.g), float(rgb.b)};
    if (ImGui::ColorEdit3(label, c, ImGuiColorEditFlags_Float)) {
        changed = true;
        for (int n = 0; n < 3; ++n)
            rgb[n] = std::clamp(double(c[n]), 0.0, 1.0);
    }
    return rgb;
}

double edit_double(const char* label, double value, double lo, double hi, bool& changed) {
    float v = float(value);
    if (ImGui::SliderFloat(label, &v, float(lo), float(hi))) {
        changed = true;
        return std::clamp(double(v), lo, hi);
    }
    return value;
}

}  // namespace

bool TransferFunctionEditor::edit(TransferFunction1D& function, const Histograms& h) {
    bool changed = false;
    auto& points = function.points;
    const Canvas canvas = begin_canvas("##tf1d", h, h.value_min, h.value_max);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const ImVec2 mouse = ImGui::GetIO().MousePos;
    const bool hovered = ImGui::IsItemHovered();

    // The point under the mouse, if any.
    int under = -1;
    for (int n = 0; n < int(points.size()); ++n) {
        const float dx = canvas.x(points[n].value) - mouse.x, dy = canvas.y(points[n].alpha) - mouse.y;
        if (dx * dx + dy * dy <= (point_radius + 3) * (point_radius + 3)) under = n;
    }
    if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && under < 0) {
        const double value = std::clamp(canvas.value(mouse.x), h.value_min, h.value_max);
        const glm::dvec4 at = function.evaluate(value);
        TransferFunctionPoint point{value, glm::dvec3(at), canvas.unit(mouse.y)};
        const auto position = std::upper_bound(points.begin(), points.end(), value,
                                               [](double v, const TransferFunctionPoint& p) { return v < p.value; });
        selected_ = int(points.insert(position, point) - points.begin());
        changed = true;
    } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under >= 0) {
        selected_ = dragging_ = under;
    } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && under >= 0 && points.size() > 1) {
        points.erase(points.begin() + under);
        selected_ = dragging_ = -1;
        changed = true;
    }
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) dragging_ = -1;
    if (dragging_ >= 0 && dragging_ < int(points.size()) && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
        // Kept between its neighbours, so the points stay sorted (an equal value makes a step).
        const double lo = dragging_ > 0 ? points[dragging_ - 1].value : h.value_min;
        const double hi = dragging_ + 1 < int(points.size()) ? points[dragging_ + 1].value : h.value_max;
        points[dragging_].value = std::clamp(canvas.value(mouse.x), std::min(lo, hi), std::max(lo, hi));
        points[dragging_].alpha = canvas.unit(mouse.y);
        changed = true;
    }

    // The opacity curve, then the points in their colours (points outside the data range are clipped).
    draw->PushClipRect(
        ImVec2(canvas.origin.x - point_radius - 2, canvas.origin.y - point_radius - 2),
        ImVec2(canvas.origin.x + canvas.size.x + point_radius + 2, canvas.origin.y + canvas.size.y + point_radius + 2),
        true);
    for (std::size_t n = 1; n < points.size(); ++n)
        draw->AddLine(ImVec2(canvas.x(points[n - 1].value), canvas.y(points[n - 1].alpha)),
                      ImVec2(canvas.x(points[n].value), canvas.y(points[n].alpha)), IM_COL32(230, 230, 230, 255), 1.5f);
    for (int n = 0; n < int(points.size()); ++n) {
        const ImVec2 centre(canvas.x(points[n].value), canvas.y(points[n].alpha));
        draw->AddCircleFilled(centre, point_radius, colour(points[n].rgb));
        draw->AddCircle(centre, point_radius + 1, n == selected_ ? IM_COL32(255, 220, 0, 255) : IM_COL32(0, 0, 0, 255),
                        0, n == selected_ ? 2.0f : 1.0f);
    }
    draw->PopClipRect();
    // The colour bar under the canvas: the function's colour, opacity shown as its brightness over black.
    const ImVec2 bar = ImGui::GetCursorScreenPos();
    const int steps = 128;
    for (int s = 0; s < steps; ++s) {
        const double v = h.value_min + (h.value_max - h.value_min) * (s + 0.5) / steps;
        const glm::dvec4 c = function.evaluate(v);
        const float x0 = bar.x + canvas.size.x * s / steps, x1 = bar.x + canvas.size.x * (s + 1) / steps;
        draw->AddRectFilled(ImVec2(x0, bar.y), ImVec2(x1, bar.y + 12), colour(glm::dvec3(c)));
    }
    ImGui::Dummy(ImVec2(canvas.size.x, 14));
    ImGui::Text("value %.4g .. %.4g, histogram log scale; %zu points", h.value_min, h.value_max, points.size());

    if (selected_ >= 0 && selected_ < int(points.size())) {
        TransferFunctionPoint& point = points[selected_];
        ImGui::Text("point %d", selected_);
        const double lo = selected_ > 0 ? points[selected_ - 1].value : std::min(h.value_min, point.value);
        const double hi =
            selected_ + 1 < int(points.size()) ? points[selected_ + 1].value : std::max(h.value_max, point.value);
        point.value = edit_double("value", point.value, lo, hi, changed);
        point.alpha = edit_double("opacity", point.alpha, 0.0, 1.0, changed);
        point.rgb = edit_rgb("colour", point.rgb, changed);
    } else {
        selected_ = -1;
        ImGui::TextDisabled("click a point to edit its colour");
    }
    return changed;
}

bool TransferFunctionEditor::edit(TransferFunction2D& function, const Histograms& h) {
    bool changed = false;
    const ImVec2 mouse = ImGui::GetIO().MousePos;
    if (auto* widgets = std::get_if<Widgets2D>(&function)) {
        // The value x gradient-magnitude histogram, log scale, gradient magnitude upwards.
        Canvas canvas{ImGui::GetCursorScreenPos(),
                      ImVec2(std::max(ImGui::GetContentRegionAvail().x, 100.0f), canvas_height), h.value_min,
                      h.value_max};
        ImDrawList* draw = ImGui::GetWindowDrawList();
        draw->AddRectFilled(canvas.origin, ImVec2(canvas.origin.x + canvas.size.x, canvas.origin.y + canvas.size.y),
                            IM_COL32(0, 0, 0, 255));
        const double log_peak = std::log1p(double(h.value_gradient_peak));
        const float cell_w = canvas.size.x / h.value_bins, cell_h = canvas.size.y / h.gradient_bins;
        for (int g = 0; g < h.gradient_bins; ++g)
            for (int v = 0; v < h.value_bins; ++v) {
                const auto count = h.value_gradient[std::size_t(g) * h.value_bins + v];
                if (!count) continue;
                const int level = int(40 + 200 * std::log1p(double(count)) / log_peak);
                const float x0 = canvas.origin.x + v * cell_w, y1 = canvas.origin.y + canvas.size.y - g * cell_h;
                draw->AddRectFilled(ImVec2(x0, y1 - cell_h), ImVec2(x0 + cell_w, y1),
                                    IM_COL32(level, level, level, 255));
            }
        ImGui::InvisibleButton("##tf2d", canvas.size,
                               ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
        const bool hovered = ImGui::IsItemHovered();
        const auto gy = [&](double gradient) { return canvas.y(gradient / h.gradient_max); };
        const auto mouse_gradient = [&] { return canvas.unit(mouse.y) * h.gradient_max; };
        auto& items = widgets->widgets;
        int under = -1;
        bool on_corner = false;
        for (int n = 0; n < int(items.size()); ++n) {
            const Widget2D& w = items[n];
            const float x0 = canvas.x(w.value_range.x), x1 = canvas.x(w.value_range.y);
            const float y0 = gy(w.gradient_range.y), y1 = gy(w.gradient_range.x);
            if (std::abs(mouse.x - x1) < 6 && std::abs(mouse.y - y0) < 6) {
                under = n;
                on_corner = true;
            } else if (mouse.x >= x0 && mouse.x <= x1 && mouse.y >= y0 && mouse.y <= y1 && !on_corner) {
                under = n;
            }
        }
        if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && under < 0) {
            Widget2D w;
            const double v = canvas.value(mouse.x), span = (h.value_max - h.value_min) * 0.05;
            w.value_range = {v - span, v + span};
            w.gradient_range = {0.0, std::max(mouse_gradient(), h.gradient_max * 0.1)};
            w.alpha = 0.5;
            items.push_back(w);
            selected_ = int(items.size()) - 1;
            changed = true;
        } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under >= 0) {
            selected_ = dragging_ = under;
            resizing_ = on_corner;
        } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && under >= 0 && items.size() > 1) {
            items.erase(items.begin() + under);
            selected_ = dragging_ = -1;
            changed = true;
        }
        if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) dragging_ = -1;
        if (dragging_ >= 0 && dragging_ < int(items.size()) && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
            Widget2D& w = items[dragging_];
            const ImVec2 delta = ImGui::GetIO().MouseDelta;
            const double dv = double(delta.x) / canvas.size.x * (h.value_max - h.value_min);
            const double dg = -double(delta.y) / canvas.size.y * h.gradient_max;
            if (resizing_) {
                w.value_range.y = std::max(w.value_range.x, w.value_range.y + dv);
                w.gradient_range.y = std::max(w.gradient_range.x, w.gradient_range.y + dg);
            } else {
                w.value_range += dv;
                const double shift = std::max(dg, -w.gradient_range.x);  // gradient magnitudes stay >= 0
                w.gradient_range += shift;
            }
            changed = changed || dv != 0.0 || dg != 0.0;
        }
        // Widgets may reach beyond the histogram (a gradient range above the volume's largest): clip to it.
        draw->PushClipRect(canvas.origin, ImVec2(canvas.origin.x + canvas.size.x, canvas.origin.y + canvas.size.y),
                           true);
        for (int n = 0; n < int(items.size()); ++n) {
            const Widget2D& w = items[n];
            const float x0 = canvas.x(w.value_range.x), x1 = canvas.x(w.value_range.y);
            const float y0 = gy(w.gradient_range.y), y1 = gy(w.gradient_range.x);
            const ImU32 outline = n == selected_ ? IM_COL32(255, 220, 0, 255) : IM_COL32(255, 255, 255, 200);
            if (w.shape == Widget2D::Shape::rectangle) {
                draw->AddRectFilled(ImVec2(x0, y0), ImVec2(x1, y1), colour(w.rgb, 0.35 + 0.5 * w.alpha));
                draw->AddRect(ImVec2(x0, y0), ImVec2(x1, y1), outline);
            } else {
                const ImVec2 apex((x0 + x1) / 2, y1), left(x0, y0), right(x1, y0);
                draw->AddTriangleFilled(apex, left, right, colour(w.rgb, 0.35 + 0.5 * w.alpha));
                draw->AddTriangle(apex, left, right, outline);
            }
            draw->AddRectFilled(ImVec2(x1 - 3, y0 - 3), ImVec2(x1 + 3, y0 + 3), outline);  // the resize corner
        }
        draw->PopClipRect();
        ImGui::Text("value x gradient magnitude (0 .. %.3g), log scale; %zu widgets", h.gradient_max, items.size());
        if (selected_ >= 0 && selected_ < int(items.size())) {
            Widget2D& w = items[selected_];
            int shape = w.shape == Widget2D::Shape::triangle ? 1 : 0;
            if (ImGui::Combo("shape", &shape, "rectangle\0triangle\0")) {
                w.shape = shape ? Widget2D::Shape::triangle : Widget2D::Shape::rectangle;
                changed = true;
            }
            w.alpha = edit_double("opacity", w.alpha, 0.0, 1.0, changed);
            w.rgb = edit_rgb("colour", w.rgb, changed);
        }
        return changed;
    }

    // Isovalue surfaces and region materials: a value line each over the value histogram, dragged sideways.
    const Canvas canvas = begin_canvas("##tflines", h, h.value_min, h.value_max);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const bool hovered = ImGui::IsItemHovered();
    std::vector<double*> values;
    std::vector<glm::dvec3*> colours;
    std::vector<double*> alphas;
    if (auto* contours = std::get_if<IsovalueContours>(&function))
        for (auto& s : contours->surfaces) {
            values.push_back(&s.value);
            colours.push_back(&s.rgb);
            alphas.push_back(&s.alpha);
        }
    if (auto* regions = std::get_if<RegionBoundaries>(&function))
        for (auto& m : regions->materials) {
            values.push_back(&m.value);
            colours.push_back(&m.rgb);
            alphas.push_back(&m.alpha);
        }
    int under = -1;
    for (int n = 0; n < int(values.size()); ++n)
        if (std::abs(canvas.x(*values[n]) - mouse.x) < 5) under = n;
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under >= 0) selected_ = dragging_ = under;
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) dragging_ = -1;
    if (dragging_ >= 0 && dragging_ < int(values.size()) && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
        // Region materials stay strictly increasing: kept between the neighbours.
        double lo = -1e300, hi = 1e300;
        if (std::holds_alternative<RegionBoundaries>(function)) {
            const double gap = (h.value_max - h.value_min) * 1e-4;
            if (dragging_ > 0) lo = *values[dragging_ - 1] + gap;
            if (dragging_ + 1 < int(values.size())) hi = *values[dragging_ + 1] - gap;
        }
        *values[dragging_] = std::clamp(canvas.value(mouse.x), lo, hi);
        changed = true;
    }
    draw->PushClipRect(canvas.origin, ImVec2(canvas.origin.x + canvas.size.x, canvas.origin.y + canvas.size.y), true);
    for (int n = 0; n < int(values.size()); ++n) {
        const float x = canvas.x(*values[n]);
        draw->AddLine(ImVec2(x, canvas.origin.y), ImVec2(x, canvas.origin.y + canvas.size.y), colour(*colours[n]),
                      n == selected_ ? 3.0f : 1.5f);
        draw->AddCircleFilled(ImVec2(x, canvas.y(*alphas[n])), point_radius, colour(*colours[n]));
    }
    draw->PopClipRect();
    ImGui::Text("%s: drag a line to move it",
                std::holds_alternative<IsovalueContours>(function) ? "isovalue surfaces" : "region materials");
    if (selected_ >= 0 && selected_ < int(values.size())) {
        *alphas[selected_] = edit_double("opacity", *alphas[selected_], 0.0, 1.0, changed);
        *colours[selected_] = edit_rgb("colour", *colours[selected_], changed);
        if (auto* contours = std::get_if<IsovalueContours>(&function)) {
            auto& width = contours->surfaces[selected_].width;
            width = std::max(1e-3, edit_double("width", width, 1e-3, 20.0, changed));
        }
    }
    return changed;
}

}  // namespace volren::viewer
