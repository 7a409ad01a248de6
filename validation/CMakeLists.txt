# The hbm command: a look at the model (hbm model) and load cases run through an FMU by the
# master (hbm run, validation/master/).
add_subdirectory(master)
# The ISO/TS 18571 objective rating (validation/rating/).
add_subdirectory(rating)
# The Khronos glTF validator (npm package gltf-validator, run by node) for the animation's test
# (issue 25): build_fmu/build.sh installs it outside the clone, in ~/.cache/hbm/npm.
find_program(HBM_NODE NAMES node nodejs)
set(HBM_GLTF_VALIDATOR "$ENV{HOME}/.cache/hbm/npm/node_modules/gltf-validator" CACHE PATH
  "The installed npm package gltf-validator (its folder)")
if(NOT HBM_NODE OR NOT EXISTS "${HBM_GLTF_VALIDATOR}/package.json")
  message(FATAL_ERROR "The glTF validator is missing (node: '${HBM_NODE}', package: "
    "'${HBM_GLTF_VALIDATOR}'): ./build_fmu/build.sh installs it (npm install --prefix "
    "~/.cache/hbm/npm gltf-validator), or pass -DHBM_GLTF_VALIDATOR=<folder of the package>")
endif()

add_executable(hbm cli/hbm.cpp cli/criteria_command.cpp cli/csv.cpp cli/model_command.cpp
  cli/kinematics_png.cpp cli/plot_png.cpp cli/png_views.cpp cli/rate_command.cpp cli/run_command.cpp
  cli/ratings_record.cpp cli/validate_command.cpp cli/validation_cases.cpp
  cli/cases/nbdl_15g_frontal.cpp cli/cases/thorax_hub.cpp cli/cases/rear_impact.cpp
  cli/cases/spine_bending.cpp cli/cases/spine_components.cpp
  cli/sweep_plots.cpp)
target_link_libraries(hbm PRIVATE hbm_human hbm_master hbm_rating hbm_warnings PNG::PNG)
# hbm sweep (issue 10): the sweep file, its runs, metrics and summaries in a library the unit
# tests link (tests/unit/test_sweep.cpp); the command and its MPI in the executable only.
add_library(hbm_sweep STATIC cli/sweep.cpp cli/criteria.cpp cli/process_pool.cpp)
target_include_directories(hbm_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(hbm_sweep PUBLIC hbm_human hbm_master PRIVATE hbm_warnings)
target_sources(hbm PRIVATE cli/sweep_command.cpp cli/mpi_world.cpp)
target_link_libraries(hbm PRIVATE hbm_sweep)
# MPI for hbm sweep across machines (optional): AUTO uses it when found, ON requires it.
set(HBM_WITH_MPI AUTO CACHE STRING "hbm sweep across machines with MPI: AUTO, ON or OFF")
set_property(CACHE HBM_WITH_MPI PROPERTY STRINGS AUTO ON OFF)
set(HBM_MPI_FOUND OFF)
if(HBM_WITH_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
elseif(HBM_WITH_MPI STREQUAL "AUTO")
  find_package(MPI COMPONENTS CXX)
elseif(NOT HBM_WITH_MPI STREQUAL "OFF")
  message(FATAL_ERROR "HBM_WITH_MPI=${HBM_WITH_MPI}: AUTO, ON or OFF")
endif()
if(MPI_CXX_FOUND AND NOT HBM_WITH_MPI STREQUAL "OFF")
  set(HBM_MPI_FOUND ON)
  set(hbm_mpi_version "MPI ${MPI_CXX_VERSION}")
  if("${MPI_CXX_LIBRARY_VERSION_STRING}" MATCHES "^([^,]+)")
    set(hbm_mpi_version "${CMAKE_MATCH_1}")
  elseif(MPIEXEC_EXECUTABLE)
    execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE hbm_mpi_v ERROR_QUIET)
    if("${hbm_mpi_v}" MATCHES "Open ?(RTE|MPI)[^0-9]*([0-9]+\\.[0-9]+(\\.[0-9]+)?)")
      set(hbm_mpi_version "OpenMPI ${CMAKE_MATCH_2}")
    endif()
  endif()
  message(STATUS "hbm sweep: MPI found (${hbm_mpi_version}): mpirun -n N hbm sweep spreads the runs over the ranks")
  target_compile_definitions(hbm PRIVATE HBM_HAVE_MPI)
  target_link_libraries(hbm PRIVATE MPI::MPI_CXX)
  set(HBM_MPIEXEC ${MPIEXEC_EXECUTABLE})
else()
  message(STATUS "hbm sweep: MPI not found (or HBM_WITH_MPI=OFF): sweeps run on one machine")
endif()
# hbm validate finds its case and the volunteer data in the source tree's validation/ (never in
# ../shared), and writes its report to validation/report/ by default.
target_compile_definitions(hbm PRIVATE HBM_VALIDATION_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The command as a user runs it.
add_test(NAME hbm_model_json COMMAND hbm model --preset 50M --json)
set_tests_properties(hbm_model_json PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "\"spine_joints\": 25,")
add_test(NAME hbm_model_custom_size COMMAND hbm model --sex female --stature 1.62 --mass 60
  --sitting-height-ratio 0.53)
set_tests_properties(hbm_model_custom_size PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "211 DoF, 25 spine joints, total mass 60.000 kg")
add_test(NAME hbm_model_rejects_impossible_stature COMMAND hbm model --sex male --stature 0.3
  --mass 70 --sitting-height-ratio 0.52)
set_tests_properties(hbm_model_rejects_impossible_stature PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "BodySize.stature = 0.3 m is outside")
add_test(NAME hbm_model_rejects_unknown_option COMMAND hbm model --statur 1.7)
set_tests_properties(hbm_model_rejects_unknown_option PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "unknown option '--statur'")
add_test(NAME hbm_model_png_and_export COMMAND hbm model --preset 5F
  --png ${CMAKE_CURRENT_BINARY_DIR}/views_5F.png --export ${CMAKE_CURRENT_BINARY_DIR}/skin_5F.glb)
set_tests_properties(hbm_model_png_and_export PROPERTIES LABELS "cli")
add_test(NAME hbm_model_save COMMAND hbm model --preset 50M --save ${CMAKE_CURRENT_BINARY_DIR}/model_50M.json)
set_tests_properties(hbm_model_save PROPERTIES LABELS "cli")

# hbm run on the test fixtures (tests/fixtures/: the mass-spring FMU and load cases, built and
# copied by tests/CMakeLists.txt).
set(hbm_cases ${PROJECT_BINARY_DIR}/tests/fixtures/load_cases)
set(hbm_run_out ${CMAKE_CURRENT_BINARY_DIR}/run_ramp)
add_test(NAME hbm_run_ramp COMMAND hbm run ${hbm_cases}/ramp.json --out ${hbm_run_out})
# stderr is not a terminal under ctest: no progress bar.
set_tests_properties(hbm_run_ramp PROPERTIES LABELS "cli" FIXTURES_SETUP hbm_run_ramp_out
  PASS_REGULAR_EXPRESSION "501 communication points.*step_count +500 +at t = 0.5 s.*real-time factor"
  FAIL_REGULAR_EXPRESSION "%  t = ")
add_test(NAME hbm_run_ramp_channels_csv COMMAND ${CMAKE_COMMAND}
  -DFILE=${hbm_run_out}/channels.csv -P ${PROJECT_SOURCE_DIR}/tests/fixtures/load_cases/check_channels.cmake)
set_tests_properties(hbm_run_ramp_channels_csv PROPERTIES LABELS "cli"
  FIXTURES_REQUIRED hbm_run_ramp_out)
# A spring coupled to the fixture (0.3 N/mm to an anchor at 0.1 m against its own 100 N/m): at
# rest at 0.075 m, the coupled force 7.5 N, at the end of the 3 s.
set(hbm_run_coupled_out ${CMAKE_CURRENT_BINARY_DIR}/run_spring_coupling)
add_test(NAME hbm_run_spring_coupling COMMAND hbm run ${hbm_cases}/spring_coupling.json
  --out ${hbm_run_coupled_out})
set_tests_properties(hbm_run_spring_coupling PROPERTIES LABELS "cli"
  FIXTURES_SETUP hbm_run_coupled_out
  PASS_REGULAR_EXPRESSION "3001 communication points.*force .*real-time factor")
add_test(NAME hbm_run_spring_coupling_rest COMMAND ${CMAKE_COMMAND}
  -DFILE=${hbm_run_coupled_out}/channels.csv
  -P ${PROJECT_SOURCE_DIR}/tests/fixtures/load_cases/check_spring_coupling.cmake)
set_tests_properties(hbm_run_spring_coupling_rest PROPERTIES LABELS "cli"
  FIXTURES_REQUIRED hbm_run_coupled_out)
# The default load case (validation/cases/nbdl_15g_frontal.json, 0.3 s) through this build's
# HumanBody.fmu: runs to the end with every output finite.
add_test(NAME hbm_run_nbdl_15g_frontal
  COMMAND hbm run ${PROJECT_SOURCE_DIR}/validation/cases/nbdl_15g_frontal.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl --fmu ${PROJECT_BINARY_DIR}/HumanBody.fmu
          --frames ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl)
set_tests_properties(hbm_run_nbdl_15g_frontal PROPERTIES LABELS "cli;loadcase"
  PASS_REGULAR_EXPRESSION "301 communication points.*head.cg.pos.x.*real-time factor.*animation.glb.*kinematics.png"
  FAIL_REGULAR_EXPRESSION "nan|inf")
# Its animation (issue 25) passes the Khronos glTF validator with 0 errors (npm package
# gltf-validator, installed by build_fmu/build.sh; validation/tools/validate_gltf.js), and the
# validator finds the error of a broken file (tests/fixtures/gltf/).
add_test(NAME hbm_run_nbdl_animation_gltf_valid
  COMMAND ${HBM_NODE} ${PROJECT_SOURCE_DIR}/validation/tools/validate_gltf.js
          ${HBM_GLTF_VALIDATOR} ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/animation.glb)
set_tests_properties(hbm_run_nbdl_animation_gltf_valid PROPERTIES LABELS "cli;loadcase"
  FIXTURES_REQUIRED nbdl_default_out
  PASS_REGULAR_EXPRESSION "animation.glb: [0-9]+ bytes, validator .*: 0 errors.* 1 animation")
add_test(NAME gltf_validator_reports_errors
  COMMAND ${HBM_NODE} ${PROJECT_SOURCE_DIR}/validation/tools/validate_gltf.js
          ${HBM_GLTF_VALIDATOR} ${PROJECT_SOURCE_DIR}/tests/fixtures/gltf/unresolved_mesh.glb)
set_tests_properties(gltf_validator_reports_errors PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "unresolved_mesh.glb: [0-9]+ bytes, validator .*: 1 errors.*error UNRESOLVED_REFERENCE")
# channels.csv records the inputs beside the outputs: sled.acc.x|y|z, x the case's pulse (its
# plateau about -14.5 g).
add_test(NAME hbm_run_nbdl_channels_have_inputs COMMAND ${CMAKE_COMMAND}
  -DFILE=${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/channels.csv
  -P ${PROJECT_SOURCE_DIR}/tests/fixtures/load_cases/check_inputs_recorded.cmake)
set_tests_properties(hbm_run_nbdl_channels_have_inputs PROPERTIES LABELS "cli;loadcase"
  FIXTURES_REQUIRED nbdl_default_out)
# The default integrator's accuracy (issue 23): the NBDL case with the former default ARKODE ERK
# (rtol 1e-6, atol 1e-8; ISO/TS 18571 R = 1.000 on every channel against the reference, CVODE BDF
# at rtol 1e-8: validation/cases/nbdl_15g_frontal_reference.json, about 5 min), then the default
# run above rated against it: every one of the 11 NBDL channels R >= 0.95, HIC15, Nij and the
# chest deflection within 3 % (validation/tools/compare_runs.py --check).
add_test(NAME hbm_run_nbdl_15g_frontal_erk
  COMMAND hbm run ${PROJECT_SOURCE_DIR}/validation/cases/nbdl_15g_frontal_erk.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl_erk --fmu ${PROJECT_BINARY_DIR}/HumanBody.fmu)
set_tests_properties(hbm_run_nbdl_15g_frontal_erk PROPERTIES LABELS "cli;loadcase"
  FIXTURES_SETUP nbdl_erk_out
  PASS_REGULAR_EXPRESSION "301 communication points.*head.cg.pos.x.*real-time factor"
  FAIL_REGULAR_EXPRESSION "nan|inf")
set_tests_properties(hbm_run_nbdl_15g_frontal PROPERTIES FIXTURES_SETUP nbdl_default_out)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME nbdl_default_integrator_accuracy
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/compare_runs.py
            ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/channels.csv
            ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl_erk/channels.csv --hbm $<TARGET_FILE:hbm> --check)
  set_tests_properties(nbdl_default_integrator_accuracy PROPERTIES LABELS "cli;loadcase"
    FIXTURES_REQUIRED "nbdl_erk_out;nbdl_default_out")
  # The shipped in-vivo factors are what the recorded identification found: written again from
  # validation/identification/result.json they equal human/data/joint_resistance/in_vivo.json
  # byte for byte (no hand edits; issue 22).
  add_test(NAME in_vivo_factors_are_the_identification_result
    COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE}
            -DSCRIPT=${PROJECT_SOURCE_DIR}/validation/tools/identify.py
            -DRESULT=${PROJECT_SOURCE_DIR}/validation/identification/result.json
            -DSHIPPED=${PROJECT_SOURCE_DIR}/human/data/joint_resistance/in_vivo.json
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/in_vivo_from_result.json
            -P ${PROJECT_SOURCE_DIR}/tests/fixtures/validate/check_in_vivo.cmake)
  set_tests_properties(in_vivo_factors_are_the_identification_result PROPERTIES LABELS "cli")
  # The seated starts shipped in resources/seated_starts are what this build settles for the
  # validation cases' set-ups, byte for byte (issue 23; re-record with
  # validation/tools/seated_starts.py --out human/data/seated_starts).
  add_test(NAME seated_starts_are_current
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/seated_starts.py
            --check ${PROJECT_SOURCE_DIR}/human/data/seated_starts --hbm $<TARGET_FILE:hbm>
            --fmu ${PROJECT_BINARY_DIR}/HumanBody.fmu)
  set_tests_properties(seated_starts_are_current PROPERTIES LABELS "cli;loadcase")
  # The same for the shipped shape fits (human/data/shape_fits; validation/tools/shape_fits.py).
  add_test(NAME shape_fits_are_current
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/shape_fits.py
            --check ${PROJECT_SOURCE_DIR}/human/data/shape_fits --hbm $<TARGET_FILE:hbm>)
  set_tests_properties(shape_fits_are_current PROPERTIES LABELS "cli")
  # The NBDL channels' consistency check runs on the shipped data and the default run.
  add_test(NAME nbdl_consistency_check
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/nbdl_consistency.py
            --model ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/channels.csv --step 50)
  set_tests_properties(nbdl_consistency_check PROPERTIES LABELS "cli;loadcase"
    FIXTURES_REQUIRED nbdl_default_out
    PASS_REGULAR_EXPRESSION "range \\(mm\\): pid_1635 .* mean .*; model -?[0-9]+ to [0-9]+")
  # The head displacement channel against the head accelerometer (issue 22): the volunteers'
  # shift is reported; the model's own head x displacement must meet its own acceleration
  # better than the tool's resolution, 0.5 ms (a consistent solution and a correct reading of the
  # channels: the head accelerometer read unrotated gives -0.5 ms).
  add_test(NAME nbdl_free_flight_check
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/nbdl_free_flight.py
            --model ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/channels.csv)
  set_tests_properties(nbdl_free_flight_check PROPERTIES LABELS "cli;loadcase"
    FIXTURES_REQUIRED nbdl_default_out
    PASS_REGULAR_EXPRESSION "lags its accelerometer's prediction by [0-9.]+ to [0-9.]+ ms.*read relative to T1 by [0-9.]+ to [0-9.]+ ms.*own acceleration [+-]0\\.0 ms")
  # What the head displacement channels are relative to (issue 22): --check fails unless the
  # head x channel is the double integral of the head and T1 x accelerations' difference (the
  # head relative to T1) within 3 mm rms in every run; hbm validate rates it so.
  add_test(NAME nbdl_head_reference_check
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/nbdl_head_reference.py
            --check --model ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/channels.csv)
  set_tests_properties(nbdl_head_reference_check PROPERTIES LABELS "cli;loadcase"
    FIXTURES_REQUIRED nbdl_default_out
    PASS_REGULAR_EXPRESSION "head x: relative to T1 within [0-2]\\.[0-9] mm rms in every run; relative to the sled [0-9]+ to [0-9]+ mm rms")
  # The volunteers' T1 rise after 160 ms against the model's (issue 22): the upward kick and
  # the vertical balance of the rise, on the shipped data and the default run.
  add_test(NAME nbdl_t1_rise_check
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/nbdl_t1_rise.py
            --model ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/channels.csv)
  set_tests_properties(nbdl_t1_rise_check PROPERTIES LABELS "cli;loadcase"
    FIXTURES_REQUIRED nbdl_default_out
    PASS_REGULAR_EXPRESSION "    model +-?[0-9.]+ +-?[0-9.]+ +-?[0-9.]+ +-?[0-9]+ .*volunteers: T1 rises at [0-9.]+ m/s or more at 170 ms; the least F/mg after it [0-9.]+")
  # The momentum balance by region (impulse_balance.py) on the default run: the head's and the
  # neck's momentum change equals the impulses of the load groups and the joints (their loads
  # are smooth enough for the 1 ms record; the contacts' fast parts need a finer one).
  add_test(NAME nbdl_impulse_balance_check
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/tools/impulse_balance.py
            ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl/channels.csv --regions head,neck --check 0.5)
  set_tests_properties(nbdl_impulse_balance_check PROPERTIES LABELS "cli;loadcase"
    FIXTURES_REQUIRED nbdl_default_out
    PASS_REGULAR_EXPRESSION "head x.*momentum change.*joints.*neck z")
endif()
# The NBDL harness computed by the master on the force ports ("belts": "none" and a belts
# coupling, 0.1 ms communication step): runs to the end with every output finite
# (tests/unit/test_fmu_coupled_harness.cpp compares it with the internal harness).
add_test(NAME hbm_run_nbdl_15g_frontal_coupled
  COMMAND hbm run ${PROJECT_SOURCE_DIR}/validation/cases/nbdl_15g_frontal_coupled.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/run_nbdl_coupled --fmu ${PROJECT_BINARY_DIR}/HumanBody.fmu)
set_tests_properties(hbm_run_nbdl_15g_frontal_coupled PROPERTIES LABELS "cli;loadcase"
  PASS_REGULAR_EXPRESSION "3001 communication points.*head.cg.pos.x.*real-time factor"
  FAIL_REGULAR_EXPRESSION "nan|inf")
# The blunt thorax hub impacts (validation/cases/thorax_hub_*.json, 80 ms at 0.2 ms steps).
foreach(v 4p3 6p7)
  add_test(NAME hbm_run_thorax_hub_${v}
    COMMAND hbm run ${PROJECT_SOURCE_DIR}/validation/cases/thorax_hub_${v}.json
            --out ${CMAKE_CURRENT_BINARY_DIR}/run_thorax_hub_${v}
            --fmu ${PROJECT_BINARY_DIR}/HumanBody.fmu)
  set_tests_properties(hbm_run_thorax_hub_${v} PROPERTIES LABELS "cli;loadcase"
    PASS_REGULAR_EXPRESSION "401 communication points.*impactor.force.*real-time factor"
    FAIL_REGULAR_EXPRESSION "nan|inf")
endforeach()
# Refused before anything runs, the key named.
function(hbm_run_refused name regex)
  add_test(NAME hbm_run_refuses_${name}
    COMMAND hbm run ${hbm_cases}/bad_${name}.json --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad_${name})
  set_tests_properties(hbm_run_refuses_${name} PROPERTIES LABELS "cli"
    PASS_REGULAR_EXPRESSION "${regex}")
endfunction()
hbm_run_refused(typo_key "bad_typo_key.json: stop_tme: unknown key 'stop_tme' \\(known keys: fmu")
hbm_run_refused(typo_input_key "inputs.force.colum: unknown key 'colum'")
# Found by fuzz_load_case (issue 24): a number beyond double range was nlohmann's out_of_range,
# which escaped the reader's catch of parse errors.
hbm_run_refused(number_overflow "bad_number_overflow.json: not valid JSON: .*number overflow")
hbm_run_refused(missing_file "inputs.force.file: no file 'no_such_pulse.csv'")
hbm_run_refused(missing_fmu "fmu: no file '../fmu_mass_spring/NoSuch.fmu'")
hbm_run_refused(unknown_unit "inputs.force.unit: unknown unit 'lbf' \\(known units: s, ms")
hbm_run_refused(wrong_quantity_unit "inputs.force.unit: 'g' measures acceleration, but 'force' is declared in N")
hbm_run_refused(unknown_output "outputs\\[1\\]: the FMU MassSpring has no variable 'velocity'")
hbm_run_refused(unknown_input "inputs.forse: the FMU MassSpring has no variable 'forse'")
hbm_run_refused(unknown_parameter "parameters.mas: the FMU MassSpring has no variable 'mas'")
hbm_run_refused(unknown_column "inputs.force.column: no column 'force_N' in .*ramp_force.csv \\(columns: time_ms, force_kN\\)")
hbm_run_refused(unknown_port "couplings\\[0\\].port: the FMU MassSpring has no port 'sternum' \\(no variable 'port.sternum.force.x'; it has no ports\\)")
hbm_run_refused(coupling_unit "couplings\\[0\\].stiffness.unit: 'N' measures force, not stiffness")
hbm_run_refused(belts_typo_key "couplings\\[0\\].belts\\[0\\].points\\[1\\].slipp: unknown key 'slipp' \\(known keys: port, anchor, slip, friction\\)")
hbm_run_refused(belts_unknown_port "couplings\\[0\\].belts\\[0\\].points\\[0\\].anchor.port: the FMU MassSpring has no port 'sternum'")
# Refused by the FMU at initialization: the function, the status and the FMU's message.
hbm_run_refused(negative_mass "parameter mass = -1 kg must be > 0.*fmi2ExitInitializationMode returned fmi2Error")
add_test(NAME hbm_run_frames_need_the_animation COMMAND hbm run ${hbm_cases}/ramp.json
  --out ${CMAKE_CURRENT_BINARY_DIR}/run_frames --frames ${CMAKE_CURRENT_BINARY_DIR}/run_frames
  --no-animation)
set_tests_properties(hbm_run_frames_need_the_animation PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "--frames draws from the animation")
add_test(NAME hbm_run_frames_of_an_fmu_without_animation COMMAND hbm run ${hbm_cases}/ramp.json
  --out ${CMAKE_CURRENT_BINARY_DIR}/run_frames --frames ${CMAKE_CURRENT_BINARY_DIR}/run_frames)
set_tests_properties(hbm_run_frames_of_an_fmu_without_animation PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "writes no animation")
add_test(NAME hbm_run_rejects_unknown_option COMMAND hbm run ${hbm_cases}/ramp.json --outt x)
set_tests_properties(hbm_run_rejects_unknown_option PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "unknown option '--outt'")

# hbm rate on a half-sine reference (1 kHz, a comment line before the header) and a copy 5 ms
# late: on the 10 kHz grid (1001 samples) the shift is 50 samples, EP = (200.2 - 50)/200.2, the
# shifted curves coincide (EM = ES = 1).
set(hbm_rate_dir ${PROJECT_SOURCE_DIR}/tests/fixtures/rating)
set(hbm_rate_files ${hbm_rate_dir}/sim_half_sine_late_5ms.csv ${hbm_rate_dir}/ref_half_sine.csv)
add_test(NAME hbm_rate_shifted_copy COMMAND hbm rate ${hbm_rate_files}
  --sim-column impactor.force --ref-column force_N)
set_tests_properties(hbm_rate_shifted_copy PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "1001 samples at 10000 Hz.*phase +EP 0.7502 +\\(shift 50 samples, 5 ms.*magnitude +EM 1.0000.*slope +ES 1.0000.*overall +R ")
add_test(NAME hbm_rate_shifted_copy_json COMMAND hbm rate ${hbm_rate_files}
  --sim-column impactor.force --ref-column force_N --json)
set_tests_properties(hbm_rate_shifted_copy_json PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "\"shift_samples\": 50,.*\"phase\": 0.7502497.*\"grade\": \"")
add_test(NAME hbm_rate_unknown_column COMMAND hbm rate ${hbm_rate_files}
  --sim-column impactor.forse --ref-column force_N)
set_tests_properties(hbm_rate_unknown_column PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "no column 'impactor.forse' \\(columns: time, impactor.force, other\\)")
add_test(NAME hbm_rate_zero_reference COMMAND hbm rate ${hbm_rate_dir}/ref_half_sine.csv
  ${hbm_rate_dir}/sim_half_sine_late_5ms.csv --sim-column force_N --ref-column other)
set_tests_properties(hbm_rate_zero_reference PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "ref.y: constant \\(0\\) over the common interval.*ref: .*sim_half_sine_late_5ms.csv, columns 'time', 'other'")
add_test(NAME hbm_rate_needs_columns COMMAND hbm rate ${hbm_rate_files})
set_tests_properties(hbm_rate_needs_columns PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "needs --sim-column NAME")

# hbm validate on fixed channels (tests/fixtures/validate/, written by make_channels.py there):
# the volunteer mean itself, put back into the model's channels (J211, SI), rates 1 on every
# channel (the conversion round trip); a copy with the head x displacement scaled by 0.7 rates
# lower on that channel only.
set(hbm_validate_dir ${PROJECT_SOURCE_DIR}/tests/fixtures/validate)
set(hbm_validate_mean_out ${CMAKE_CURRENT_BINARY_DIR}/validate_mean)
set(hbm_r1 " +1\\.0000 +1\\.0000 +1\\.0000 +1\\.0000 +1\\.0000 excellent ")
add_test(NAME hbm_validate_volunteer_mean COMMAND hbm validate
  --channels-from ${hbm_validate_dir}/channels_volunteer_mean.csv --out ${hbm_validate_mean_out})
set_tests_properties(hbm_validate_volunteer_mean PROPERTIES LABELS "cli"
  FIXTURES_SETUP hbm_validate_mean_out
  PASS_REGULAR_EXPRESSION "0 to 299 ms.*head_x_disp${hbm_r1}.*head_z_disp${hbm_r1}.*head_y_rotation${hbm_r1}.*head_x_accel${hbm_r1}.*t1_x_disp${hbm_r1}.*t1_z_disp${hbm_r1}.*t1_y_rotation${hbm_r1}.*head_y_angular_accel${hbm_r1}.*8 of 8 channels reach the median volunteer")
add_test(NAME hbm_validate_volunteer_mean_report COMMAND ${CMAKE_COMMAND}
  -DDIR=${hbm_validate_mean_out} -P ${hbm_validate_dir}/check_report.cmake)
set_tests_properties(hbm_validate_volunteer_mean_report PROPERTIES LABELS "cli"
  FIXTURES_REQUIRED hbm_validate_mean_out)
add_test(NAME hbm_validate_scaled_channel COMMAND hbm validate
  --channels-from ${hbm_validate_dir}/channels_head_x_disp_scaled.csv
  --out ${CMAKE_CURRENT_BINARY_DIR}/validate_scaled)
set_tests_properties(hbm_validate_scaled_channel PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "head_x_disp +[01]\\.[0-9]+ +[01]\\.[0-9]+ +0\\.[0-9]+ +[01]\\.[0-9]+ +0\\.[0-9]+ .*head_z_disp${hbm_r1}.*head_y_angular_accel${hbm_r1}.*7 of 8 channels reach")
add_test(NAME hbm_validate_json COMMAND hbm validate --json
  --channels-from ${hbm_validate_dir}/channels_volunteer_mean.csv
  --out ${CMAKE_CURRENT_BINARY_DIR}/validate_json)
set_tests_properties(hbm_validate_json PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "\"goals_met\": 8,.*\"channel\": \"head_x_disp\",.*\"model\": {.*\"grade\": \"excellent\".*\"volunteers\": {.*\"pid_1635\": {.*\"volunteer_median_overall\": 0\\.[0-9]+,.*\"goal_met\": true")
add_test(NAME hbm_validate_missing_channel COMMAND hbm validate
  --channels-from ${hbm_rate_dir}/ref_half_sine.csv --out ${CMAKE_CURRENT_BINARY_DIR}/validate_bad)
set_tests_properties(hbm_validate_missing_channel PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "ref_half_sine.csv: no column 'head.cg.pos.x' \\(columns: time, force_N")
add_test(NAME hbm_validate_rejects_unknown_option COMMAND hbm validate --channels x.csv --json)
set_tests_properties(hbm_validate_rejects_unknown_option PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "unknown option or argument '--channels'")
# The record and its check, the README table (tests/fixtures/validate/check_record.cmake): on the
# fixture channels, a record written with --record, then checked against copies of it with one
# score raised by 0.05 (fails, naming it), raised by 0.015 (passes), lowered by 0.05 (passes,
# listed as higher), with a score that no run gives (fails); --readme writes the table of a
# record into a file and --readme-check tells it from another record's.
add_test(NAME hbm_validate_record_check COMMAND ${CMAKE_COMMAND} -DHBM=$<TARGET_FILE:hbm>
  -DCHANNELS=${hbm_validate_dir}/channels_head_x_disp_scaled.csv
  -DDIR=${CMAKE_CURRENT_BINARY_DIR}/validate_record -P ${hbm_validate_dir}/check_record.cmake)
set_tests_properties(hbm_validate_record_check PROPERTIES LABELS "cli")
# A run that fails (no such FMU) fails its case with the run's message, and the exit status.
add_test(NAME hbm_validate_failed_run COMMAND hbm validate --case thorax_hub --jobs 2
  --fmu ${CMAKE_CURRENT_BINARY_DIR}/no_such.fmu --out ${CMAKE_CURRENT_BINARY_DIR}/validate_failed)
set_tests_properties(hbm_validate_failed_run PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "end +thorax_hub_4p3 +FAILED in [0-9.]+ s.*hbm run validation/cases/thorax_hub_4p3.json failed \\(exit status 1\\); the end of [^\n]*run.txt:\nhbm run: error: [^\n]*fmu: no file '[^']*no_such.fmu'.*thorax_hub: FAILED.*1 case\\(s\\), 1 failed, wall time")
# --until: the NBDL case rated over the start of the record only (the volunteers too); a what-if
# that needs --out and is never recorded.
add_test(NAME hbm_validate_until COMMAND hbm validate
  --channels-from ${hbm_validate_dir}/channels_volunteer_mean.csv --until 160
  --out ${CMAKE_CURRENT_BINARY_DIR}/validate_until)
set_tests_properties(hbm_validate_until PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "0 to 160 ms.*head_x_disp${hbm_r1}.*head_y_angular_accel${hbm_r1}.*8 of 8 channels reach the median volunteer")
add_test(NAME hbm_validate_until_needs_out COMMAND hbm validate
  --channels-from ${hbm_validate_dir}/channels_volunteer_mean.csv --until 160)
set_tests_properties(hbm_validate_until_needs_out PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "--until 160: a what-if report needs --out DIR")
add_test(NAME hbm_validate_until_not_recorded COMMAND hbm validate --until 160
  --out ${CMAKE_CURRENT_BINARY_DIR}/validate_until_rec --record ${CMAKE_CURRENT_BINARY_DIR}/r.json)
set_tests_properties(hbm_validate_until_not_recorded PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "--until 160: not with --record, --check or --readme")
add_test(NAME hbm_validate_until_rejects_text COMMAND hbm validate --until 16O --out x)
set_tests_properties(hbm_validate_until_rejects_text PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "--until 16O: not a number > 0")
add_test(NAME hbm_validate_rejects_bad_jobs COMMAND hbm validate --jobs 0)
set_tests_properties(hbm_validate_rejects_bad_jobs PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "--jobs 0: not a whole number >= 1")
# The README's ratings table is the one the recorded ratings give (hbm validate --readme
# README.md writes it).
add_test(NAME hbm_validate_readme_table COMMAND hbm validate
  --readme-check ${PROJECT_SOURCE_DIR}/README.md
  --record ${PROJECT_SOURCE_DIR}/validation/report/ratings.json)
set_tests_properties(hbm_validate_readme_table PROPERTIES LABELS "cli")
# The whole validation: every case's runs (in parallel, one process each) and evaluations,
# checked against the recorded ratings (validation/report/ratings.json): fails when a case fails,
# a score is lower by more than 0.02 than recorded, or a recorded score is missing.
add_test(NAME hbm_validate_all COMMAND hbm validate
  --out ${CMAKE_CURRENT_BINARY_DIR}/validate_all
  --check ${PROJECT_SOURCE_DIR}/validation/report/ratings.json
  --fmu ${PROJECT_BINARY_DIR}/HumanBody.fmu)
# Its exit status counts (no PASS_REGULAR_EXPRESSION, which would make CTest ignore it).
set_tests_properties(hbm_validate_all PROPERTIES LABELS "cli;loadcase"
  FIXTURES_SETUP hbm_validate_all_out
  FAIL_REGULAR_EXPRESSION "not reported|[^a-z](nan|inf)[^a-z]")
# The NBDL case also reports the three channels the volunteer data does not have, every one found
# in the run's record: each in the report's table with finite peaks.
add_test(NAME hbm_validate_all_reported_channels COMMAND ${CMAKE_COMMAND}
  -DREPORT=${CMAKE_CURRENT_BINARY_DIR}/validate_all/report.md
  -P ${PROJECT_SOURCE_DIR}/tests/fixtures/validate/reported_channels.cmake)
set_tests_properties(hbm_validate_all_reported_channels PROPERTIES LABELS "cli;loadcase"
  FIXTURES_REQUIRED hbm_validate_all_out)
# The spine component case (no runs: the joint laws of human/data/joint_resistance/spine.json
# against the component tests there): every level-direction scored; the Nightingale and Yamamoto
# flexion and extension levels, inside their corridors at the unit tests' five moments, stay
# inside along the whole window.
add_test(NAME hbm_validate_spine_components COMMAND hbm validate --case spine_components
  --out ${CMAKE_CURRENT_BINARY_DIR}/validate_spine_components)
set_tests_properties(hbm_validate_spine_components PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "nightingale_o_c2_flexion +1\\.00 .*nightingale_c6_c7_extension +1\\.00 .*panjabi_c6c7_axial_rotation_neg +[01]\\.[0-9][0-9] .*yamamoto_l1l2_flexion +1\\.00 .*yamamoto_l5s1_extension +1\\.00 .*demetropoulos_t12_l5_flexion +[01]\\.[0-9][0-9] .*[0-9]+ of 69 level-directions inside at every sampled angle"
  FAIL_REGULAR_EXPRESSION "nan|inf")
# The spine bending case (no runs: a static equilibrium of the 50M model's S1-T8 joints): the
# curve reaches 30 deg in flexion and in extension (the case fails if the angle does not increase
# with the moment or an equilibrium is not found), and the work of the force along the load path
# equals the joint laws' elastic energy at its end within 1 % (the equilibria's check).
add_test(NAME hbm_validate_spine_bending COMMAND hbm validate --case spine_bending
  --out ${CMAKE_CURRENT_BINARY_DIR}/validate_spine_bending)
set_tests_properties(hbm_validate_spine_bending PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "10 deg +flexion [0-9.]+ N m +extension -[0-9.]+ N m.*20 deg +flexion [0-9.]+ N m +extension -[0-9.]+ N m.*30 deg +flexion [0-9.]+ N m +extension -[0-9.]+ N m.*energy balance: flexion work [0-9.]+ J, energy [0-9.]+ J, difference 0\\.[0-9]+ %; extension work [0-9.]+ J, energy [0-9.]+ J, difference 0\\.[0-9]+ %"
  FAIL_REGULAR_EXPRESSION "nan|inf|no equilibrium|does not increase")
# The rear impact case's figures from the whole validation's run (rear_impact.json beside its
# report): finite, the head moves rearward relative to the sled and rebounds, NIC lies in
# (0, 100) m^2/s^2, the head reaches the restraint after the pulse onset
# (tests/fixtures/validate/check_rear_impact.cmake).
add_test(NAME hbm_validate_rear_impact_figures COMMAND ${CMAKE_COMMAND}
  -DDIR=${CMAKE_CURRENT_BINARY_DIR}/validate_all -P ${hbm_validate_dir}/check_rear_impact.cmake)
set_tests_properties(hbm_validate_rear_impact_figures PROPERTIES LABELS "cli;loadcase"
  FIXTURES_REQUIRED hbm_validate_all_out)

# hbm sweep (issue 10) on tests/fixtures/sweep/: 4 body sizes x 2 pulse scales through the NBDL
# case for 20 ms, with 1 worker, 2 workers and (with MPI) 2 ranks: the same summary (without
# wall_time_s), 8 rows with status ok (compare_summaries.cmake).
set(hbm_sweep_dir ${PROJECT_SOURCE_DIR}/tests/fixtures/sweep)
set(hbm_sweep_fmu ${PROJECT_BINARY_DIR}/HumanBody.fmu)
set(hbm_sweep_summaries "")
# A sweep started again resumes: the sweeps' folders removed first, so that every test runs.
add_test(NAME hbm_sweep_clean COMMAND ${CMAKE_COMMAND} -E rm -rf
  ${CMAKE_CURRENT_BINARY_DIR}/sweep_workers_1 ${CMAKE_CURRENT_BINARY_DIR}/sweep_workers_2
  ${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi_2 ${CMAKE_CURRENT_BINARY_DIR}/sweep_impossible)
set_tests_properties(hbm_sweep_clean PROPERTIES LABELS "cli;loadcase"
  FIXTURES_SETUP hbm_sweep_clean)
foreach(w 1 2)
  add_test(NAME hbm_sweep_workers_${w} COMMAND hbm sweep ${hbm_sweep_dir}/small.json
    --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_workers_${w} --workers ${w} --fmu ${hbm_sweep_fmu})
  set_tests_properties(hbm_sweep_workers_${w} PROPERTIES LABELS "cli;loadcase"
    FIXTURES_SETUP hbm_sweep_summaries FIXTURES_REQUIRED hbm_sweep_clean
    PASS_REGULAR_EXPRESSION "small.json: 8 runs, 8 ok, 0 failed. 8 run now in [0-9.]+ s wall time with ${w} worker"
    FAIL_REGULAR_EXPRESSION "resume:")
  list(APPEND hbm_sweep_summaries ${CMAKE_CURRENT_BINARY_DIR}/sweep_workers_${w}/summary.csv)
endforeach()
if(HBM_MPI_FOUND AND HBM_MPIEXEC)
  # CI runs as root: OpenMPI refuses that unless told.
  add_test(NAME hbm_sweep_mpi_2_ranks COMMAND ${HBM_MPIEXEC} --oversubscribe -n 2
    $<TARGET_FILE:hbm> sweep ${hbm_sweep_dir}/small.json
    --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi_2 --workers 1 --fmu ${hbm_sweep_fmu})
  set_tests_properties(hbm_sweep_mpi_2_ranks PROPERTIES LABELS "cli;loadcase"
    FIXTURES_SETUP hbm_sweep_summaries FIXTURES_REQUIRED hbm_sweep_clean
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
    PASS_REGULAR_EXPRESSION "small.json: 8 runs, 8 ok, 0 failed. 8 run now in [0-9.]+ s wall time with 1 worker\\(s\\) on each of 2 MPI ranks")
  list(APPEND hbm_sweep_summaries ${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi_2/summary.csv)
endif()
add_test(NAME hbm_sweep_same_summaries COMMAND ${CMAKE_COMMAND} "-DFILES=${hbm_sweep_summaries}"
  -DROWS=8 -P ${hbm_sweep_dir}/compare_summaries.cmake)
set_tests_properties(hbm_sweep_same_summaries PROPERTIES LABELS "cli;loadcase"
  FIXTURES_REQUIRED hbm_sweep_summaries)
# A body size the model refuses: that run fails with the model's message naming the stature,
# the other finishes, exit status 1.
add_test(NAME hbm_sweep_impossible_body COMMAND hbm sweep ${hbm_sweep_dir}/impossible_body.json
  --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_impossible --workers 2 --fmu ${hbm_sweep_fmu})
set_tests_properties(hbm_sweep_impossible_body PROPERTIES LABELS "cli;loadcase"
  FIXTURES_REQUIRED hbm_sweep_clean FIXTURES_SETUP hbm_sweep_impossible_out
  PASS_REGULAR_EXPRESSION "run_0001 ok in .*impossible_body.json: 2 runs, 1 ok, 1 failed..*run_0002 failed: [^\n]*stature = 0.3 m is outside")
# That sweep started again: nothing runs; with --retry-failed the failed run alone runs.
add_test(NAME hbm_sweep_retry_failed COMMAND ${CMAKE_COMMAND} -DHBM=$<TARGET_FILE:hbm>
  -DSWEEP=${hbm_sweep_dir}/impossible_body.json -DFMU=${hbm_sweep_fmu}
  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sweep_impossible -P ${hbm_sweep_dir}/retry_failed.cmake)
set_tests_properties(hbm_sweep_retry_failed PROPERTIES LABELS "cli;loadcase"
  FIXTURES_REQUIRED hbm_sweep_impossible_out)
# Refused before anything runs (exit status 2, no run folder): a typo in a key, a parameter the
# FMU does not have.
add_test(NAME hbm_sweep_rejects_typo COMMAND ${CMAKE_COMMAND} -DHBM=$<TARGET_FILE:hbm>
  -DSWEEP=${hbm_sweep_dir}/typo.json -DFMU=${hbm_sweep_fmu}
  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sweep_typo
  "-DREGEX=typo.json: vary.pulse_scales: unknown key 'pulse_scales' \\(known keys: body, pulse_scale, parameters\\)"
  -P ${hbm_sweep_dir}/refused_before_run.cmake)
set_tests_properties(hbm_sweep_rejects_typo PROPERTIES LABELS "cli")
add_test(NAME hbm_sweep_rejects_unknown_parameter COMMAND ${CMAKE_COMMAND}
  -DHBM=$<TARGET_FILE:hbm> -DSWEEP=${hbm_sweep_dir}/unknown_parameter.json
  -DFMU=${hbm_sweep_fmu} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sweep_unknown_parameter
  "-DREGEX=run_0001's load case is refused: .*parameters.torso_angel: the FMU HumanBody has no variable 'torso_angel'"
  -P ${hbm_sweep_dir}/refused_before_run.cmake)
set_tests_properties(hbm_sweep_rejects_unknown_parameter PROPERTIES LABELS "cli")
# Resume: one run's result.json deleted, that run alone runs again (resume.cmake).
add_test(NAME hbm_sweep_resume COMMAND ${CMAKE_COMMAND} -DHBM=$<TARGET_FILE:hbm>
  -DSWEEP=${hbm_sweep_dir}/resume.json -DFMU=${hbm_sweep_fmu}
  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sweep_resume -P ${hbm_sweep_dir}/resume.cmake)
set_tests_properties(hbm_sweep_resume PROPERTIES LABELS "cli;loadcase")
# --list: the runs and their values, nothing run or written.
add_test(NAME hbm_sweep_list COMMAND hbm sweep ${hbm_sweep_dir}/small.json --list
  --fmu ${hbm_sweep_fmu})
set_tests_properties(hbm_sweep_list PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "8 runs \\(grid\\); body, sex, stature_m, mass_kg, sitting_height_ratio, pulse_scale, posture_maintenance.settle_time\nrun_0001  body=5F  sex=female .*pulse_scale=0.8  posture_maintenance.settle_time=0.1\n.*run_0008  body=custom  sex=female  stature_m=1.7  mass_kg=65.0  sitting_height_ratio=0.53  pulse_scale=1.2  posture_maintenance.settle_time=0.1\n")
add_test(NAME hbm_sweep_rejects_bad_workers COMMAND hbm sweep ${hbm_sweep_dir}/small.json
  --out x --workers 0)
set_tests_properties(hbm_sweep_rejects_bad_workers PROPERTIES LABELS "cli"
  PASS_REGULAR_EXPRESSION "--workers 0: not a whole number >= 1")
# The shipped sweeps (validation/sweeps/): every key and every run's load case accepted by the
# FMU (--list checks them all before it prints), and the expected number of runs.
foreach(pair "body_sizes_nbdl:30" "population_sample:50" "throughput_nbdl:4")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 sweep)
  list(GET pair 1 runs)
  add_test(NAME hbm_sweep_shipped_${sweep} COMMAND hbm sweep
    ${PROJECT_SOURCE_DIR}/validation/sweeps/${sweep}.json --list --fmu ${hbm_sweep_fmu})
  set_tests_properties(hbm_sweep_shipped_${sweep} PROPERTIES LABELS "cli"
    PASS_REGULAR_EXPRESSION "${sweep}.json: ${runs} runs \\(grid\\)")
endforeach()
