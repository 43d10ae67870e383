add_executable(flatlattice-corridor corridor.cpp)
target_link_libraries(flatlattice-corridor PRIVATE flatlattice::flatlattice flatlattice_warnings)
