add_executable(flatlattice-primitives primitives.cpp)
target_link_libraries(flatlattice-primitives PRIVATE flatlattice::flatlattice flatlattice_warnings)
install(TARGETS flatlattice-primitives RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
