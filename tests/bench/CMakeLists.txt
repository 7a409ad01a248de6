# Benchmarks (not tests): Google Benchmark programs in build/bin/.
find_package(benchmark REQUIRED)
add_executable(hbm_bench_engine bench_engine.cpp)
target_link_libraries(hbm_bench_engine PRIVATE hbm_human hbm_warnings benchmark::benchmark)
if(HBM_WITH_MUJOCO)
  target_link_libraries(hbm_bench_engine PRIVATE mujoco::mujoco)
  target_compile_definitions(hbm_bench_engine PRIVATE HBM_WITH_MUJOCO=1)
endif()

# The FMU through the master, and the model's construction stages.
add_executable(hbm_bench_fmu bench_fmu.cpp)
target_link_libraries(hbm_bench_fmu PRIVATE hbm_human hbm_master hbm_warnings benchmark::benchmark)
add_dependencies(hbm_bench_fmu HumanBody_fmu)
target_compile_definitions(hbm_bench_fmu PRIVATE HBM_FMU_FILE="${HBM_FMU_FILE}"
  HBM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The forward-dynamics stages of the seated occupant (contact, belts, joint resistance, aba).
add_executable(hbm_bench_contact bench_contact.cpp)
target_link_libraries(hbm_bench_contact PRIVATE hbm_human hbm_warnings benchmark::benchmark)
