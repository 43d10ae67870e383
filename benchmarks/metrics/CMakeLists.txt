# Benchmark and test support, not installed: the dense collision oracle and the measures of a
# solution path (MotionMetrics.h). The benchmark tools and the tests link it statically.
add_library(flatlattice_metrics STATIC MotionMetrics.cpp)
target_include_directories(flatlattice_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(flatlattice_metrics PUBLIC flatlattice::flatlattice PRIVATE flatlattice_warnings)
set_target_properties(flatlattice_metrics PROPERTIES POSITION_INDEPENDENT_CODE ON)
