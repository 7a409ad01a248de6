# The ISO/TS 18571 objective rating of a simulated curve against a reference (hbm rate, the
# validation reports). Two curves in, scores out: no FMI, no human model.
add_library(hbm_rating STATIC src/iso18571.cpp)
target_include_directories(hbm_rating PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hbm_rating PRIVATE hbm_warnings)
