# Benchmark and test support, not installed: the dense collision oracle and the measures of a
# solution path (MotionMetrics.h), the benchmark queries (Queries.h, RandomQueries.h) and the
# replica of the authors' acceptance rule (AuthorsRule.h). The benchmark tools and the tests link
# it statically.
add_library(flatlattice_bench_support STATIC MotionMetrics.cpp)
target_include_directories(flatlattice_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(flatlattice_bench_support PUBLIC flatlattice::flatlattice PRIVATE flatlattice_warnings)
set_target_properties(flatlattice_bench_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
