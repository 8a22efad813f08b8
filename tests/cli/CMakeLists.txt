# The CLI's contract: exit status, one-line errors that name the file or key, --help everywhere, --stats output.
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(cli $<TARGET_FILE:volren>)

# volren_cli_test(NAME EXPECT MATCH COMMAND... [SETUP ...] [CHECK_FILE f])
function(volren_cli_test name expect match)
  cmake_parse_arguments(PARSE_ARGV 3 case "" "CHECK_FILE" "COMMAND;SETUP")
  set(extra)
  if(case_SETUP)
    list(JOIN case_SETUP "|" setup)
    list(APPEND extra "-DSETUP=${setup}")
  endif()
  if(case_CHECK_FILE)
    list(APPEND extra -DCHECK_FILE=${case_CHECK_FILE})
  endif()
  list(JOIN case_COMMAND "|" command)
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${command}" -DEXPECT=${expect} "-DMATCH=${match}" -DWORK_DIR=${work}
                   ${extra} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 180)
endfunction()

foreach(sub render info generate plan convert)
  volren_cli_test(help_${sub} success "Usage" COMMAND ${cli} ${sub} --help)
endforeach()
volren_cli_test(help success "render.*info.*generate" COMMAND ${cli} --help)

# Working paths.
volren_cli_test(generate_then_info success "dims: +20 x 16 x 12.*value range: +0 .. 255"
                SETUP ${cli} generate ramp -o ${work}/ramp.nrrd --dims 20 16 12 --axis 2
                COMMAND ${cli} info ${work}/ramp.nrrd)
volren_cli_test(info_json success "\"dims\":\\[197,233,189\\].*\"type\":\"uint8\""
                COMMAND ${cli} info --json ${PROJECT_SOURCE_DIR}/datasets/mni152_t1_1mm.nii.gz)
# A time series (tests/cli/data/series.nrrd: 3 frames, frame t holding 10t .. 10t + 7): info names the frame count
# and describes frame 0 unless --time picks another; a scene must pick one with volume.time.
volren_cli_test(info_time_series success "frames: +3 \\(a time series; showing frame 0\\).*value range: +0 .. 7"
                COMMAND ${cli} info ${data}/series.nrrd)
volren_cli_test(info_time_series_frame success "\"frames\":3.*\"max\":27.*\"min\":20.*\"time\":2"
                COMMAND ${cli} info --json --time 2 ${data}/series.nrrd)
volren_cli_test(info_time_series_scene success "showing frame 2.*value range: +20 .. 27"
                COMMAND ${cli} info ${data}/series_frame_2.json)
volren_cli_test(time_series_without_frame error "series.nrrd: is a 4D time series of 3 frames: choose one with volume.time"
                COMMAND ${cli} render ${data}/series_no_frame.json -o ${work}/series.png)
volren_cli_test(info_time_out_of_range error "volume.time = 3 is out of range"
                COMMAND ${cli} info --time 3 ${data}/series.nrrd)
volren_cli_test(info_nan_inf success "NaN voxels: +3.*Inf voxels: +2" COMMAND ${cli} info ${data}/nan_inf.json)
volren_cli_test(render_stats success
                "\"load_seconds\":[0-9.e-]+.*\"rays\":[1-9][0-9]*.*\"renderer\":\"cpu\".*\"samples\":[1-9][0-9]*.*\"seconds\":.*\"setup_seconds\":.*\"width\":64"
                COMMAND ${cli} render ${data}/small.json -o ${work}/small.exr --stats --threads 1
                CHECK_FILE ${work}/small.exr)
volren_cli_test(render_repeat success "\"frame_seconds\":\\[[0-9.e-]+,[0-9.e-]+,[0-9.e-]+\\]"
                COMMAND ${cli} render ${data}/small.json -o ${work}/repeat.png --stats --repeat 3 --quiet)
volren_cli_test(render_repeat_zero error "--repeat"
                COMMAND ${cli} render ${data}/small.json -o ${work}/repeat.png --repeat 0)
volren_cli_test(render_set_and_renderer success "\"height\":24.*\"width\":32"
                COMMAND ${cli} render ${data}/small.json -o ${work}/set.png --renderer cpu --set image.width=32
                        --set image.height=24 --set shading=none --set filter=nearest --stats)

# Bad input: one line, non-zero exit, naming the file or key.
volren_cli_test(missing_scene error "nope.json: cannot open scene file" COMMAND ${cli} render ${work}/nope.json -o ${work}/x.png)
volren_cli_test(invalid_json error "bad_json.json: invalid JSON" COMMAND ${cli} render ${data}/bad_json.json -o ${work}/x.png)
volren_cli_test(unknown_key error "unknown_key.json: sampling.stepsize: unknown key"
                COMMAND ${cli} render ${data}/unknown_key.json -o ${work}/x.png)
volren_cli_test(out_of_range error "sampling.early_termination: 2 is out of range"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --set sampling.early_termination=2)
volren_cli_test(unknown_renderer error "renderer: unknown renderer 'gpu9'"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --renderer gpu9)
volren_cli_test(bad_set error "--set 'sampling': expected key.path=value"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --set sampling)
volren_cli_test(missing_volume error "missing_volume.json.*does_not_exist.nrrd"
                COMMAND ${cli} render ${data}/missing_volume.json -o ${work}/x.png)
volren_cli_test(truncated_raw error "truncated.raw"
                COMMAND ${cli} render ${data}/truncated_raw.json -o ${work}/x.png)
volren_cli_test(bad_output_format error "x.jpg: unsupported image format"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.jpg)
volren_cli_test(unknown_generator error "unknown generator 'cube'" COMMAND ${cli} generate cube -o ${work}/c.nrrd)
volren_cli_test(info_missing_file error "absent.nrrd" COMMAND ${cli} info ${work}/absent.nrrd)
volren_cli_test(memory_budget error "memory budget"
                COMMAND ${cli} info --max-memory 1M ${PROJECT_SOURCE_DIR}/datasets/mni152_t1_1mm.nii.gz)
# render refuses a volume over --max-memory before allocating it: a generated one (512^3 uint16 = 256 MiB against
# 100M) and a file whose header alone says it is over the budget (64^3 uint16 = 512 KiB against 100K).
volren_cli_test(render_memory_budget_generated error "volume: generate: sphere.*exceeds the memory budget"
                COMMAND ${cli} render ${data}/small.json -o ${work}/budget.png --max-memory 100M
                        "--set" "volume.dims=[512,512,512]" --set volume.type=uint16)
# A volume over --max-memory (issue 17): an uncompressed file renders read in place, in bricks cached within the
# budget (--stats says so); a compressed one is refused naming the budget and the command that converts it; a
# budget below the bricks two threads hold at once is refused before the frame. Each case writes files of its own:
# ctest runs them side by side, and one case's generate truncating the file another is reading failed CI once.
volren_cli_test(render_memory_budget_file success "\"bricks\":\\{.*\"budget_bytes\":409600.*\"evictions\""
                SETUP ${cli} generate sphere -o ${work}/budget64.nrrd --dims 64 64 64 --type uint16
                COMMAND ${cli} render ${data}/small.json -o ${work}/budget.png --max-memory 400K --brick-size 16
                        --threads 2 --stats -q "--set" "volume={\"path\":\"${work}/budget64.nrrd\"}")
volren_cli_test(render_memory_budget_compressed error
                "mni152_t1_1mm.nii.gz: volume of 197x233x189 voxels needs 8.3 MiB, more than the memory budget of 1.0 MiB \\(this format is decoded whole: raise --max-memory, or volren convert .*OUT.nrrd where it fits"
                COMMAND ${cli} render ${data}/small.json -o ${work}/budget.png --max-memory 1M
                        "--set" "volume={\"path\":\"${PROJECT_SOURCE_DIR}/datasets/mni152_t1_1mm.nii.gz\"}")
volren_cli_test(render_memory_budget_too_small_for_bricks error "memory budget of 100 KiB holds fewer bricks than 2 threads"
                SETUP ${cli} generate sphere -o ${work}/budget64_small.nrrd --dims 64 64 64 --type uint16
                COMMAND ${cli} render ${data}/small.json -o ${work}/budget_small.png --max-memory 100K --threads 2
                        "--set" "volume={\"path\":\"${work}/budget64_small.nrrd\"}")
volren_cli_test(render_brick_size_not_a_power_of_two error "--brick-size: 12 is not a power of two"
                COMMAND ${cli} render ${data}/small.json -o ${work}/budget.png --brick-size 12)
volren_cli_test(convert_compressed success "wrote .*head.nrrd \\(197x233x189 uint8, loaded whole"
                COMMAND ${cli} convert ${PROJECT_SOURCE_DIR}/datasets/mni152_t1_1mm.nii.gz ${work}/head.nrrd)
volren_cli_test(convert_needs_nrrd error "out.png: the output must be a .nrrd file"
                COMMAND ${cli} convert ${PROJECT_SOURCE_DIR}/datasets/mni152_t1_1mm.nii.gz ${work}/out.png)

# Cropping and clipping (issue 18): the plan's cut stage runs when the scene asks for it and says what it cuts; a
# crop box beside the volume is refused naming both boxes; the cut renders.
volren_cli_test(plan_cut success "run   cut .*crop box and 1 clip plane: each ray's interval cut at 7 half-spaces"
                COMMAND ${cli} plan ${data}/small.json "--set" "crop={\"min\":[2,2,2],\"max\":[12,13,14]}"
                        "--set" "clip_planes=[{\"point\":[5,5,5],\"normal\":[1,1,0]}]")
volren_cli_test(plan_no_cut success "skip  cut .*not needed: no crop or clip_planes" COMMAND ${cli} plan ${data}/small.json)
volren_cli_test(render_crop_beside_the_volume error
                "small.json: crop: the box \\[100, 100, 100\\] .. \\[200, 200, 200\\] does not overlap the volume's bounds \\[0, 0, 0\\] .. \\[15, 15, 15\\]"
                COMMAND ${cli} render ${data}/small.json -o ${work}/crop_beside.png
                        "--set" "crop={\"min\":[100,100,100],\"max\":[200,200,200]}")
volren_cli_test(render_cut success "\"rays\":[1-9]"
                COMMAND ${cli} render ${data}/small.json -o ${work}/cut.png --stats
                        "--set" "crop={\"min\":[2,2,2],\"max\":[12,13,14]}"
                        "--set" "clip_planes=[{\"point\":[5,5,5],\"normal\":[1,1,0]}]"
                CHECK_FILE ${work}/cut.png)

# VTK's blend modes (issue 18): the plan names the mode's compositing; isosurface renders on the CPU and is refused by
# the slicers in one line; a blend mode's own key without the mode is refused.
volren_cli_test(plan_isosurface success "compositing .*isosurface: 2 value\\(s\\), each ray's first crossing found by bisection"
                COMMAND ${cli} plan ${data}/small.json --set optics=isosurface "--set" "isosurface={\"values\":[40,120]}")
volren_cli_test(render_isosurface success "\"optics\":\"isosurface\""
                COMMAND ${cli} render ${data}/small.json -o ${work}/isosurface.png --stats --set optics=isosurface
                        "--set" "isosurface={\"values\":[40,120]}"
                CHECK_FILE ${work}/isosurface.png)
volren_cli_test(render_isosurface_gl3d error "optics: 'isosurface' is not available in gl3d"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --renderer gl3d --set optics=isosurface
                        "--set" "isosurface={\"values\":[40]}")
volren_cli_test(isosurface_without_the_mode error "isosurface: applies to optics isosurface only"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.png "--set" "isosurface={\"values\":[40]}")

# Gradient opacity (issue 18): an unshaded scene computes gradients for it and the plan shows its table; it renders
# (on the scalar kernel, which --stats names); it is refused with pre-integration in one line naming the key.
volren_cli_test(plan_gradient_opacity success
                "run   gradients .*gradient opacity scales each sample's opacity by its magnitude"
                COMMAND ${cli} plan ${data}/small.json --set shading=none
                        "--set" "gradient_opacity={\"points\":[{\"value\":0,\"alpha\":0},{\"value\":30,\"alpha\":1}]}")
volren_cli_test(render_gradient_opacity success "gradient opacity is not in the packet kernel"
                COMMAND ${cli} render ${data}/small.json -o ${work}/gradient_opacity.png --stats
                        "--set" "gradient_opacity={\"points\":[{\"value\":0,\"alpha\":0},{\"value\":30,\"alpha\":1}]}"
                CHECK_FILE ${work}/gradient_opacity.png)
volren_cli_test(render_gradient_opacity_stats success "\"name\":\"gradient_opacity_table\",\"per_frame\":false"
                COMMAND ${cli} render ${data}/small.json -o ${work}/gradient_opacity_stats.png --stats
                        "--set" "gradient_opacity={\"points\":[{\"value\":0,\"alpha\":0},{\"value\":30,\"alpha\":1}]}")
volren_cli_test(gradient_opacity_preintegrated error
                "small.json: gradient_opacity: is not available with classification preintegrated"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --set classification=preintegrated
                        "--set" "gradient_opacity={\"points\":[{\"value\":0,\"alpha\":1}]}")

# glray through the CLI, on each headless context: --stats carries what a benchmark needs (frame seconds, samples,
# the shader variant); settings it cannot honour are one-line errors naming the key. Skipped without a context.
if(VOLREN_WITH_GL)
  foreach(context egl osmesa)
    volren_cli_test(render_glray_stats_${context} success
                    "\"gl\":{\"context\":\"${context}.*\"variant\":\"post 1d trilinear phong skipping early-termination\".*\"renderer\":\"glray\".*\"samples\":[1-9][0-9]*.*\"seconds\":[0-9.e-]+"
                    COMMAND ${cli} render ${data}/small.json -o ${work}/glray_${context}.png --renderer glray
                            --gl-context ${context} --stats
                    CHECK_FILE ${work}/glray_${context}.png)
    set_tests_properties(cli.render_glray_stats_${context} PROPERTIES LABELS "cli;gl"
                         SKIP_REGULAR_EXPRESSION "OpenGL 4.5 (core )?context|cannot make the context current|eglGetPlatformDisplayEXT")
  endforeach()
  volren_cli_test(render_glray_pre error "small.json: classification: 'pre' is not available in glray"
                  COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --renderer glray --set classification=pre)
  volren_cli_test(render_glray_catmull_rom error "small.json: filter: 'catmull_rom' is not available in glray"
                  COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --renderer glray --set filter=catmull_rom)
  set_tests_properties(cli.render_glray_pre cli.render_glray_catmull_rom PROPERTIES LABELS "cli;gl"
                       SKIP_REGULAR_EXPRESSION "no OpenGL 4.5 context")
  # gl3d's half-angle shadows: the variant and the light buffer in --stats; glray's light volume among the stages;
  # gl2d's one-line error.
  volren_cli_test(render_gl3d_shadows_stats success
                  "\"light_buffer\":[1-9][0-9]*.*\"variant\":\"SHADING SHADOWS\".*\"renderer\":\"gl3d\""
                  COMMAND ${cli} render ${data}/small.json -o ${work}/gl3d_shadows.png --renderer gl3d --stats
                          --set shadows.quality=medium
                  CHECK_FILE ${work}/gl3d_shadows.png)
  volren_cli_test(render_glray_shadows_stats success
                  "\"variant\":\"post 1d trilinear phong skipping early-termination shadows\".*\"name\":\"light_volume\",\"per_frame\":true"
                  COMMAND ${cli} render ${data}/small.json -o ${work}/glray_shadows.png --renderer glray --stats
                          --set shadows=true
                  CHECK_FILE ${work}/glray_shadows.png)
  volren_cli_test(render_gl2d_shadows error "small.json: shadows: not available in gl2d: half-angle slicing needs slices at any angle"
                  COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --renderer gl2d --set shadows=true)
  set_tests_properties(cli.render_gl3d_shadows_stats cli.render_glray_shadows_stats cli.render_gl2d_shadows PROPERTIES LABELS "cli;gl"
                       SKIP_REGULAR_EXPRESSION "no OpenGL 4.5 context")
endif()

# volren plan and the stages in --stats (docs/effects.md).
volren_cli_test(plan_text success "run   gradients.*skip  light_volume +- +not needed: no shadows.*estimated memory"
                COMMAND ${cli} plan ${data}/small.json --set shading={})
volren_cli_test(plan_json_unshaded success "\"name\":\"gradients\",\"per_frame\":false,\"runs\":false"
                COMMAND ${cli} plan ${data}/small.json --json --set shading=none)
volren_cli_test(plan_shadows success "\"name\":\"light_volume\",\"per_frame\":true,\"runs\":true"
                COMMAND ${cli} plan ${data}/small.json --json --set shadows=true)
volren_cli_test(render_stats_stages success
                "\"optics\":\"absorption\".*\"stages\":\\[.*\"name\":\"classification_table\""
                COMMAND ${cli} render ${data}/small.json -o ${work}/absorption.png --stats --set optics=absorption)
volren_cli_test(optics_unknown error "small.json: optics: unknown optical model 'xray'"
                COMMAND ${cli} render ${data}/small.json -o ${work}/x.png --set optics=xray)
# sampling.max_error: the plan prints the step it chose and why (docs/effects.md section 5).
volren_cli_test(plan_max_error success "step: [0-9.e-]+ voxels \\(chosen for sampling.max_error, measured by the pilot\\).*sampling: step [0-9.e-]+ voxels, post, estimated RMSE [0-9.e-]+, early termination [0-9.]+ \\(max_error 0.004: classified signal varies.*measured by the pilot on 64x48 rays at [0-9] steps.*run   sampling_pilot"
                COMMAND ${cli} plan ${data}/small.json --set "sampling={\"max_error\":0.004}")
volren_cli_test(plan_max_error_json success "\"sampling\":\\{\"classification\":\"post\",\"early_termination\":[0-9.]+,\"estimated_error\":[0-9.e-]+,\"max_error\":0.004,\"model_step\":[0-9.e-]+,\"pilot\":\\{\"errors\":\\[[0-9.e,-]+\\],\"height\":48,"
                COMMAND ${cli} plan ${data}/small.json --json --set "sampling={\"max_error\":0.004}")
volren_cli_test(render_stats_max_error success "\"sampling\":\\{\"classification\":\"post\",\"early_termination\":[0-9.]+,\"estimated_error\":[0-9.e-]+,\"max_error\":0.004,.*\"reason\":\"max_error 0.004: .*measured by the pilot.*\"name\":\"sampling_pilot\""
                COMMAND ${cli} render ${data}/small.json -o ${work}/max_error.png --stats --set "sampling={\"max_error\":0.004}")
volren_cli_test(max_error_with_step error "small.json: sampling.max_error: give either 'step' or 'max_error', not both"
                COMMAND ${cli} plan ${data}/small.json --set "sampling={\"step\":0.5,\"max_error\":0.004}")
volren_cli_test(max_error_out_of_range error "small.json: sampling.max_error:"
                COMMAND ${cli} plan ${data}/small.json --set "sampling={\"max_error\":0}")
volren_cli_test(shadows_without_emission error "shadows: absorption has no emission to shadow"
                COMMAND ${cli} plan ${data}/small.json --set optics=absorption --set shadows=true)
