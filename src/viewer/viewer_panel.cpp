#include "viewer_window.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include <imgui_stdlib.h>

#include "bindings.h"

namespace volren::viewer {

namespace {

template <class Enum, std::size_t N>
bool combo(const char* label, Enum& value, const Enum (&choices)[N]) {
    bool changed = false;
    if (ImGui::BeginCombo(label, std::string(to_string(value)).c_str())) {
        for (Enum choice : choices)
            if (ImGui::Selectable(std::string(to_string(choice)).c_str(), choice == value)) {
                changed = choice != value;
                value = choice;
            }
        ImGui::EndCombo();
    }
    return changed;
}

bool slider(const char* label, double& value, double lo, double hi, const char* format = "%.3f", bool log = false) {
    float v = float(value);
    if (!ImGui::SliderFloat(label, &v, float(lo), float(hi), format, log ? ImGuiSliderFlags_Logarithmic : 0))
        return false;
    value = std::clamp(double(v), lo, hi);
    return true;
}

}  // namespace

void ViewerApp::draw_panel() {
    const ImGuiViewport* main = ImGui::GetMainViewport();
    ImGui::SetNextWindowPos(main->Pos);
    ImGui::SetNextWindowSize(ImVec2(viewport().x, main->Size.y));
    ImGui::Begin("volren", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::PushItemWidth(ImGui::GetWindowWidth() * 0.5f);  // room for the labels on the right

    // What each setting costs: the UI's frame rate and the last frame's render time at its resolution.
    ImGui::Text("UI %.0f fps | %s frame %.1f ms at 1/%d res", ImGui::GetIO().Framerate,
                std::string(to_string(scene_.renderer)).c_str(), shown_.render_seconds * 1e3, shown_.divisor);
    ImGui::Text("image %dx%d | set-up %.0f ms%s", shown_.image.width(), shown_.image.height(),
                shown_.setup_seconds * 1e3,
                scene_.renderer == RendererKind::cpu && !progressive_.finished() ? " | refining" : "");
    // A time series: the frame shown (only that frame is read; everything else stays as it is).
    refresh_volume_facts();
    if (facts_.time_frames > 1) {
        const auto* file = std::get_if<VolumeFromFile>(&scene_.volume_source);
        int frame = file ? std::max(0, file->time_frame) : 0;
        const std::string format = "frame %d (0 to " + std::to_string(facts_.time_frames - 1) + ")";
        if (ImGui::SliderInt("time", &frame, 0, facts_.time_frames - 1, format.c_str(), ImGuiSliderFlags_AlwaysClamp) &&
            file && frame != file->time_frame)
            set_scene_key("volume.time", std::to_string(frame));
    }
    if (error_) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
        ImGui::TextWrapped("%s", error_->c_str());
        ImGui::PopStyleColor();
        if (ImGui::SmallButton("dismiss")) error_.reset();
    }
    Scene candidate = scene_;
    bool changed = false;            // anything but the transfer functions
    bool functions_changed = false;  // the transfer functions (Renderer::set_transfer_functions takes them)

    // The transfer function first: it is what a user spends the time on.
    if (ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen)) {
        functions_changed |= slider("opacity unit distance", candidate.transfer_function.opacity_unit_distance, 0.01,
                                    100.0, "%.3f", true);
        if (candidate.transfer_function_2d)
            functions_changed |= editor_.edit(*candidate.transfer_function_2d, facts_.histograms);
        else functions_changed |= editor_.edit(candidate.transfer_function, facts_.histograms);
        if (!candidate.transfer_function_2d) {
            // Gradient opacity (docs/scene-format.md section 22): switching it on or off makes a new renderer (it
            // needs gradients); moving its points only rebuilds the tables.
            bool modulated = candidate.gradient_opacity.has_value();
            if (ImGui::Checkbox("gradient opacity", &modulated)) {
                if (modulated) candidate.gradient_opacity = GradientOpacity{{{0.0, 0.0}, {gradient_slider_max(), 1.0}}};
                else candidate.gradient_opacity.reset();
                changed = true;
            }
            if (candidate.gradient_opacity) functions_changed |= edit_gradient_opacity(*candidate.gradient_opacity);
        }
        ImGui::InputText("preset file", &preset_path_);
        ImGui::InputText("preset name", &preset_name_);
        if (ImGui::Button("Import ParaView preset")) {
            import_preset(preset_path_, preset_name_ == "volren" ? "" : preset_name_);
            candidate = scene_;
            functions_changed = false;
        }
        ImGui::SameLine();
        if (ImGui::Button("Export")) export_preset(preset_path_, preset_name_);
    }
    if (ImGui::CollapsingHeader("Rendering", ImGuiTreeNodeFlags_DefaultOpen)) {
        // Every renderer; one that cannot render the scene as it is says why when picked.
        int renderer = 0;
        while (all_renderer_kinds[renderer] != scene_.renderer)
            ++renderer;
        if (ImGui::Combo("renderer", &renderer, "cpu\0gl2d\0gl3d\0glray\0")) {
            candidate.renderer = all_renderer_kinds[renderer];
            changed = true;
        }
        const Classification classifications[] = {Classification::pre, Classification::pre_grey, Classification::post,
                                                  Classification::preintegrated};
        changed |= combo("classification", candidate.classification, classifications);
        // The optical model and VTK's blend modes (docs/scene-format.md section 19), with each mode's own setting.
        const Optics models[] = {
            Optics::emission_absorption, Optics::absorption,        Optics::emission, Optics::maximum_intensity,
            Optics::minimum_intensity,   Optics::average_intensity, Optics::additive, Optics::isosurface};
        if (combo("optics", candidate.optics, models)) {
            changed = true;
            const VolumeStatistics range = volume_statistics(scene_);
            if (candidate.optics == Optics::isosurface && candidate.isosurfaces.values.empty())
                candidate.isosurfaces.values = {0.5 * (range.min + range.max)};
        }
        if (candidate.optics == Optics::isosurface || candidate.optics == Optics::average_intensity) {
            const VolumeStatistics range = volume_statistics(scene_);
            if (candidate.optics == Optics::isosurface) {
                int count = static_cast<int>(candidate.isosurfaces.values.size());
                if (ImGui::SliderInt("isosurfaces", &count, 1, 4)) {
                    candidate.isosurfaces.values.resize(static_cast<std::size_t>(count), 0.5 * (range.min + range.max));
                    changed = true;
                }
                for (std::size_t n = 0; n < candidate.isosurfaces.values.size(); ++n) {
                    ImGui::PushID(static_cast<int>(n));
                    changed |= slider("isovalue", candidate.isosurfaces.values[n], range.min, range.max, "%.2f");
                    ImGui::PopID();
                }
            } else {
                bool ranged = candidate.average_range.has_value();
                if (ImGui::Checkbox("average within a range", &ranged)) {
                    if (ranged) candidate.average_range = AverageIntensityRange{range.min, range.max};
                    else candidate.average_range.reset();
                    changed = true;
                }
                if (candidate.average_range) {
                    changed |= slider("range low", candidate.average_range->low, range.min,
                                      candidate.average_range->high, "%.2f");
                    changed |= slider("range high", candidate.average_range->high, candidate.average_range->low,
                                      range.max, "%.2f");
                }
            }
        }
        const Filter filters[] = {Filter::nearest, Filter::trilinear, Filter::tricubic_bspline, Filter::catmull_rom};
        changed |= combo("filter", candidate.filter, filters);
        const GradientOperator operators[] = {GradientOperator::central, GradientOperator::sobel,
                                              GradientOperator::zucker_hummel};
        changed |= combo("gradient", candidate.gradient, operators);
        changed |= slider("step (voxels)", candidate.sampling.step, 0.05, 4.0, "%.3f", true);
        changed |= slider("early termination", candidate.sampling.early_termination, 0.5, 1.0);
        changed |= ImGui::Checkbox("empty-space skipping", &candidate.sampling.empty_space_skipping);
        ImGui::SameLine();
        changed |= ImGui::Checkbox("jitter", &candidate.sampling.jitter);
        float background[3] = {float(candidate.image.background.r), float(candidate.image.background.g),
                               float(candidate.image.background.b)};
        if (ImGui::ColorEdit3("background", background, ImGuiColorEditFlags_Float)) {
            for (int c = 0; c < 3; ++c)
                candidate.image.background[c] = std::clamp(double(background[c]), 0.0, 1.0);
            changed = true;
        }
    }
    if (ImGui::CollapsingHeader("Lighting", ImGuiTreeNodeFlags_DefaultOpen)) {
        bool shaded = candidate.shading.has_value();
        if (ImGui::Checkbox("shading (Blinn-Phong)", &shaded)) {
            if (shaded) {
                candidate.shading = shading_switched_off_.value_or(PhongShading{});
            } else {
                shading_switched_off_ = candidate.shading;
                candidate.shading.reset();
            }
            changed = true;
        }
        if (candidate.shading) {
            PhongShading& s = *candidate.shading;
            changed |= slider("ambient", s.ambient, 0.0, 1.0);
            changed |= slider("diffuse", s.diffuse, 0.0, 1.0);
            changed |= slider("specular", s.specular, 0.0, 1.0);
            changed |= slider("shininess", s.shininess, 1.0, 200.0, "%.1f", true);
            changed |= ImGui::Checkbox("headlight", &s.headlight);
            if (!s.headlight) {
                float d[3] = {float(s.light_direction.x), float(s.light_direction.y), float(s.light_direction.z)};
                if (ImGui::SliderFloat3("light direction", d, -1.0f, 1.0f)) {
                    const glm::dvec3 v(d[0], d[1], d[2]);
                    const double length = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
                    if (length > 1e-6) {
                        s.light_direction = v / length;
                        changed = true;
                    }
                }
            }
        }
    }
    if (ImGui::CollapsingHeader("Cut: crop box and clip planes")) changed |= edit_cut(candidate.cut);
    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::InputText("save to", &save_path_);
        if (ImGui::Button("Save scene")) save_scene(save_path_);
        ImGui::SameLine();
        if (ImGui::Button("Reset view")) {
            camera_->reset();
            last_change_ = Clock::now();
        }
        ImGui::InputText("load", &load_path_);
        if (ImGui::Button("Load scene")) load_scene_file(load_path_);
        ImGui::SameLine();
        if (ImGui::Button("Help (H)")) show_help_ = !show_help_;
    }
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    ImGui::TextWrapped(
        "%s%s", presenter_.description().c_str(),
        window_.reports_context_loss() ? ", robust context" : " (not robust: a lost context goes unreported)");
    ImGui::PopStyleColor();
    ImGui::PopItemWidth();
    ImGui::End();
    if (changed) change_scene(std::move(candidate), "setting");
    else if (functions_changed) change_transfer_functions(std::move(candidate), "transfer function");
}

double ViewerApp::gradient_slider_max() const {
    // The largest central difference the data can have, its range over the finest spacing (Sobel and Zucker-Hummel
    // average differences, so they stay below it), and a quarter of it as the default point: most boundaries lie
    // well below the extreme.
    const VolumeStatistics range = volume_statistics(scene_);
    const glm::dvec3 spacing = volume_grid(scene_).spacing();
    const double finest = std::min({spacing.x, spacing.y, spacing.z});
    const double largest = range.max > range.min ? (range.max - range.min) / finest : 1.0;
    return 0.25 * largest;
}

bool ViewerApp::edit_gradient_opacity(GradientOpacity& function) const {
    bool changed = false;
    const double top = 4.0 * gradient_slider_max();
    int count = static_cast<int>(function.points.size());
    if (ImGui::SliderInt("gradient points", &count, 1, 6)) {
        function.points.resize(static_cast<std::size_t>(count), function.points.back());
        changed = true;
    }
    for (std::size_t n = 0; n < function.points.size(); ++n) {
        ImGui::PushID(static_cast<int>(n) + 1000);
        GradientOpacityPoint& point = function.points[n];
        // Each point's magnitude between its neighbours', so the points stay sorted as the scene requires.
        const double lo = n > 0 ? function.points[n - 1].gradient_magnitude : 0.0;
        const double hi = n + 1 < function.points.size() ? function.points[n + 1].gradient_magnitude : top;
        ImGui::PushItemWidth(ImGui::GetWindowWidth() * 0.22f);  // both on one line
        changed |= slider("|gradient|", point.gradient_magnitude, lo, std::max(lo, hi), "%.2f");
        ImGui::SameLine();
        changed |= slider("factor", point.alpha, 0.0, 1.0, "%.2f");
        ImGui::PopItemWidth();
        ImGui::PopID();
    }
    return changed;
}

bool ViewerApp::edit_cut(CutRegion& cut) const {
    // World coordinates, as the scene file has them (docs/scene-format.md section 21); each drag moves a face of the
    // crop box or the plane, kept within the volume's world box (and a crop box's max above its min).
    const VolumeGrid& grid = volume_grid(scene_);
    const glm::dvec3 low = grid.world_bounds_min(), high = grid.world_bounds_max();
    const float speed = float(glm::length(high - low) / 400.0);
    bool changed = false;
    bool cropped = cut.crop.has_value();
    if (ImGui::Checkbox("crop", &cropped)) {
        if (cropped) cut.crop = CropBox{low, high};
        else cut.crop.reset();
        changed = true;
    }
    auto drag3 = [&](const char* label, glm::dvec3& value, const glm::dvec3& lo, const glm::dvec3& hi) {
        float v[3] = {float(value.x), float(value.y), float(value.z)};
        if (!ImGui::DragFloat3(label, v, speed, 0.0f, 0.0f, "%.1f")) return false;
        for (int axis = 0; axis < 3; ++axis)
            value[axis] = std::clamp(double(v[axis]), lo[axis], hi[axis]);
        return true;
    };
    if (cut.crop) {
        const glm::dvec3 gap = (high - low) * 1e-3;  // a crop box keeps some thickness on every axis
        changed |= drag3("crop min", cut.crop->min, low, cut.crop->max - gap);
        changed |= drag3("crop max", cut.crop->max, cut.crop->min + gap, high);
    }
    int planes = static_cast<int>(cut.clip_planes.size());
    if (ImGui::SliderInt("clip planes", &planes, 0, max_clip_planes)) {
        const double z = grid.world_centre().z;
        cut.clip_planes.resize(static_cast<std::size_t>(planes),
                               ClipPlane{{grid.world_centre().x, grid.world_centre().y, z}, {0.0, 0.0, 1.0}});
        changed = true;
    }
    for (std::size_t n = 0; n < cut.clip_planes.size(); ++n) {
        ImGui::PushID(static_cast<int>(n));
        ClipPlane& plane = cut.clip_planes[n];
        changed |= drag3("point", plane.point, low, high);
        float d[3] = {float(plane.normal.x), float(plane.normal.y), float(plane.normal.z)};
        if (ImGui::SliderFloat3("normal", d, -1.0f, 1.0f)) {
            const glm::dvec3 v(d[0], d[1], d[2]);
            const double length = glm::length(v);
            if (length > 1e-6) {
                plane.normal = v / length;
                changed = true;
            }
        }
        ImGui::PopID();
    }
    return changed;
}

void ViewerApp::draw_help() {
    ImGui::SetNextWindowPos(ImVec2(viewport().x + 20 * ui_scale_, 20 * ui_scale_), ImGuiCond_Appearing);
    ImGui::Begin("Help: mouse and keys", &show_help_, ImGuiWindowFlags_AlwaysAutoResize);
    if (ImGui::BeginTable("bindings", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
        for (const Binding& b : bindings()) {
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(b.input);
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(b.action);
        }
        ImGui::EndTable();
    }
    ImGui::End();
}

}  // namespace volren::viewer
