# libFuzzer targets (issue 24), built only with -DHBM_FUZZ=ON and clang (build_fmu/fuzz.sh): every
# library of the project compiled with -fsanitize=fuzzer-no-link,address,undefined, each target
# linked with -fsanitize=fuzzer. Their seed corpora are in corpus/<target>/; fuzz.sh runs them.
#   fuzz_state       fmi2DeSerializeFMUstate, fmi2SetFMUstate, one fmi2DoStep (the FMU's code
#                    linked in, its resources the source tree's human/data)
#   fuzz_load_case   hbm run's load-case reader (read_load_case)
#   fuzz_posture     the posture string (parse_posture, posture_text round trip)
#   fuzz_model_json  the model JSON reader (read_model_file)
set(HBM_FUZZ_TARGETS fuzz_state fuzz_load_case fuzz_posture fuzz_model_json)
foreach(name ${HBM_FUZZ_TARGETS})
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE hbm_human hbm_warnings)
endforeach()
target_sources(fuzz_state PRIVATE ${PROJECT_SOURCE_DIR}/fmu_src/src/human_body_fmu.cpp)
target_link_libraries(fuzz_state PRIVATE hbm_fmu_variables)
target_compile_definitions(fuzz_state PRIVATE HBM_FUZZ_RESOURCES="${HBM_DATA_DIR}")
target_link_libraries(fuzz_load_case PRIVATE hbm_master)
target_compile_definitions(fuzz_load_case PRIVATE
  HBM_FUZZ_EXISTING_FILE="${PROJECT_SOURCE_DIR}/README.md"
  HBM_FUZZ_CASE_DATA="${PROJECT_SOURCE_DIR}/validation/cases/data")
add_custom_target(fuzz_all DEPENDS ${HBM_FUZZ_TARGETS})
