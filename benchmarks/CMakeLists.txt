add_executable(flatlattice-corridor corridor.cpp)
target_link_libraries(flatlattice-corridor PRIVATE flatlattice_bench_support flatlattice_warnings)
add_executable(flatlattice-skir skir.cpp)
target_link_libraries(flatlattice-skir PRIVATE flatlattice_bench_support flatlattice_warnings)

# Google Benchmark micro-benchmarks (Debian's libbenchmark-dev)
find_package(benchmark REQUIRED)
add_executable(flatlattice-micro micro.cpp)
target_link_libraries(flatlattice-micro PRIVATE flatlattice_bench_support benchmark::benchmark flatlattice_warnings)
target_compile_definitions(flatlattice-micro PRIVATE FLATLATTICE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(flatlattice-experiments experiments.cpp)
target_link_libraries(flatlattice-experiments PRIVATE flatlattice::flatlattice flatlattice_warnings)
target_include_directories(flatlattice-experiments PRIVATE ${PROJECT_SOURCE_DIR}/src)  # internal OmplCompat.h
# LatticePlanner against OMPL's planners in ompl::tools::Benchmark (doc/benchmarks.md)
find_package(Boost REQUIRED COMPONENTS program_options)
add_executable(flatlattice-benchmark benchmark.cpp)
target_link_libraries(flatlattice-benchmark PRIVATE flatlattice_bench_support Boost::program_options flatlattice_warnings)
install(TARGETS flatlattice-benchmark RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# flatlattice-report (scripts/benchmark_report.py): the campaign's tables and box plots from the
# database ompl_benchmark_statistics makes of the logs. Installed beside flatlattice-benchmark, and
# linked into the build tree's bin/ as in an install.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scripts/benchmark_report.py ${PROJECT_BINARY_DIR}/bin/flatlattice-report SYMBOLIC)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/benchmark_report.py DESTINATION ${CMAKE_INSTALL_BINDIR}
  RENAME flatlattice-report)
# The measured figures of doc/reliability.md: safety of returned trajectories, promptness
add_executable(flatlattice-reliability reliability.cpp)
target_link_libraries(flatlattice-reliability PRIVATE flatlattice_bench_support flatlattice_warnings)
target_compile_definitions(flatlattice-reliability PRIVATE FLATLATTICE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
