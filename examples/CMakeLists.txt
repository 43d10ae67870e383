add_executable(flatlattice-primitives primitives.cpp)
target_link_libraries(flatlattice-primitives PRIVATE flatlattice::flatlattice flatlattice_warnings)
install(TARGETS flatlattice-primitives RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

find_package(Boost REQUIRED COMPONENTS program_options)
add_executable(flatlattice-plan plan.cpp)
target_link_libraries(flatlattice-plan PRIVATE flatlattice::flatlattice Boost::program_options
  nlohmann_json::nlohmann_json flatlattice_warnings)
# the bundled scenes and the plotting script, found in the source tree or installed in share/
target_compile_definitions(flatlattice-plan PRIVATE FLATLATTICE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS flatlattice-plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flatlattice/scenes)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flatlattice)
