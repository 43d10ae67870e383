add_executable(flatlattice-primitives primitives.cpp)
target_link_libraries(flatlattice-primitives PRIVATE flatlattice::flatlattice flatlattice_warnings)
install(TARGETS flatlattice-primitives RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The README's C++ quick start is an excerpt of this program (ctest runs it and checks the excerpt).
add_executable(flatlattice-quadrotor quadrotor.cpp)
target_link_libraries(flatlattice-quadrotor PRIVATE flatlattice::flatlattice flatlattice_warnings)
install(TARGETS flatlattice-quadrotor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

find_package(Boost REQUIRED COMPONENTS program_options)
add_executable(flatlattice-plan plan.cpp)
target_link_libraries(flatlattice-plan PRIVATE flatlattice::flatlattice Boost::program_options
  nlohmann_json::nlohmann_json flatlattice_warnings)
# The bundled scenes and the plotting script are found beside the binary, in ../share/flatlattice:
# installed there, and linked there in the build tree (bin/ and share/ as in an install).
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/flatlattice)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/examples/scenes ${PROJECT_BINARY_DIR}/share/flatlattice/scenes SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scripts/plot.py ${PROJECT_BINARY_DIR}/share/flatlattice/plot.py SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scripts/view.py ${PROJECT_BINARY_DIR}/share/flatlattice/view.py SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scripts/flatlattice_outputs.py ${PROJECT_BINARY_DIR}/share/flatlattice/flatlattice_outputs.py SYMBOLIC)
target_include_directories(flatlattice-plan PRIVATE ${PROJECT_SOURCE_DIR}/src)  # internal OmplCompat.h
install(TARGETS flatlattice-plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The flight loop through a map a sensor reveals (doc/flight.md); its top view is fly_plot.py's.
add_executable(flatlattice-fly fly.cpp)
target_link_libraries(flatlattice-fly PRIVATE flatlattice::flatlattice Boost::program_options
  nlohmann_json::nlohmann_json flatlattice_warnings)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scripts/fly_plot.py ${PROJECT_BINARY_DIR}/share/flatlattice/fly_plot.py SYMBOLIC)
install(TARGETS flatlattice-fly RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/fly_plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flatlattice)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flatlattice/scenes)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flatlattice)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/view.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flatlattice)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/flatlattice_outputs.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flatlattice)
