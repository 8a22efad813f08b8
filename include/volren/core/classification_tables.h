#pragma once
// The classification tables a scene's renderer reads, built once per transfer function and shared by every
// renderer: the CPU raycaster reads them, the GL renderers upload them. Rebuilt only when the transfer functions
// or the step change (as VTK's mappers rebuild theirs on the transfer function's modification time), each rebuild
// stamped with a new revision so that an uploaded copy knows it is stale.

#include <cstddef>
#include <cstdint>
#include <optional>

#include <volren/core/classification_table.h>
#include <volren/core/gradient_opacity.h>
#include <volren/core/preintegration_table.h>
#include <volren/core/render_settings.h>
#include <volren/core/transfer_function.h>
#include <volren/core/transfer_function_2d.h>

namespace volren {

/// Which tables to build.
struct ClassificationTableSpec {
    Classification classification = Classification::post;
    Optics optics = Optics::emission_absorption;
    /// Also the base tables: the transfer function's own opacity (for one opacity unit distance), which
    /// pre-classification interpolates and a light volume's extinction comes from.
    bool base_tables = false;
    std::size_t preintegration_resolution = 256;  ///< Preintegration::resolution
};

/// The data the tables cover.
struct ClassificationDomain {
    double value_min = 0.0;  ///< the volume's finite data range (VolumeStatistics)
    double value_max = 1.0;
    bool integer_data = false;  ///< integer voxels: the 1D table's size (ClassificationTable::recommended_entries)
    /// The 2D tables' gradient axis and the gradient opacity table's span; 0 without gradients.
    float max_gradient_magnitude = 0.0f;
};

class ClassificationTables {
public:
    /// step_world: the ray's sample spacing in world units (checked_step_world).
    /// gradient_opacity: with a 1d function only (renderer_capabilities.h).
    ClassificationTables(const TransferFunction1D& function, const std::optional<TransferFunction2D>& function_2d,
                         const std::optional<GradientOpacity>& gradient_opacity, const ClassificationTableSpec& spec,
                         const ClassificationDomain& domain, double step_world);

    /// New functions (the kind, 1d or 2D, may change only where the caller has what the new kind reads: gradients
    /// for a 2D function). Rebuilds every table; a new revision.
    void set_transfer_functions(const TransferFunction1D& function,
                                const std::optional<TransferFunction2D>& function_2d,
                                const std::optional<GradientOpacity>& gradient_opacity);
    /// A new step: rebuilds every table; a new revision.
    void set_step(double step_world);

    /// post with a 1d function: colour and opacity corrected for the step (maximum_intensity: for one opacity
    /// unit distance, as it classifies one value per ray).
    const std::optional<ClassificationTable>& table_1d() const { return table_1d_; }
    /// post with a 2D function.
    const std::optional<ClassificationTable2D>& table_2d() const { return table_2d_; }
    /// With gradient opacity: the factor each sample's (or, pre-classified, each voxel's) opacity is modulated by
    /// (opacity_over(alpha, factor)), over the domain's gradient magnitudes.
    const std::optional<GradientOpacityTable>& gradient_opacity_table() const { return gradient_opacity_table_; }
    /// preintegrated.
    const std::optional<PreintegrationTable>& preintegration() const { return preintegration_; }
    /// When spec.base_tables: the uncorrected opacity, 1d or 2D as the function.
    const std::optional<ClassificationTable>& base_table_1d() const { return base_table_1d_; }
    const std::optional<ClassificationTable2D>& base_table_2d() const { return base_table_2d_; }
    /// A 1d table for another step (gl2d's slice spacing differs per stack): the size and mapping of table_1d.
    ClassificationTable table_1d_for_step(double step_world) const;
    /// The number of entries of a 1d table over this domain.
    std::size_t entries_1d() const;

    /// pre and pre_grey correct each interpolated opacity for the step: 1 - (1 - alpha)^ratio with this ratio.
    double opacity_step_ratio() const { return step_world_ / function_1d_.opacity_unit_distance; }
    double step_world() const { return step_world_; }
    const TransferFunction1D& function_1d() const { return function_1d_; }
    const std::optional<TransferFunction2D>& function_2d() const { return function_2d_; }
    const std::optional<GradientOpacity>& gradient_opacity() const { return gradient_opacity_; }
    const ClassificationTableSpec& spec() const { return spec_; }
    /// 1 for the first build, one more for each rebuild.
    std::uint64_t revision() const { return revision_; }
    /// Memory the tables hold (gradient opacity's table included).
    std::uint64_t bytes() const;
    /// Seconds the last build spent on gradient opacity's table (0 without one), and its bytes: --stats reports it
    /// as a stage of its own.
    double gradient_opacity_seconds() const { return gradient_opacity_seconds_; }
    std::uint64_t gradient_opacity_bytes() const {
        return gradient_opacity_table_ ? gradient_opacity_table_->size() * sizeof(float) : 0;
    }

private:
    void build();

    TransferFunction1D function_1d_;
    std::optional<TransferFunction2D> function_2d_;
    std::optional<GradientOpacity> gradient_opacity_;
    ClassificationTableSpec spec_;
    ClassificationDomain domain_;
    double step_world_;
    std::uint64_t revision_ = 0;
    std::optional<ClassificationTable> table_1d_, base_table_1d_;
    std::optional<ClassificationTable2D> table_2d_, base_table_2d_;
    std::optional<PreintegrationTable> preintegration_;
    std::optional<GradientOpacityTable> gradient_opacity_table_;
    double gradient_opacity_seconds_ = 0.0;
};

}  // namespace volren
