# The rooms of the library, one target each; the arrows between them are one-way:
#
#   core  <-  ompl  <-  planner
#                  <-  collision
#   io    ->  planner, collision
#   flight -> io
#
# core is Eigen only; ompl adds OMPL; planner is the search on top of ompl; collision adds FCL,
# octomap, assimp, nanoflann and yaml-cpp, privately; io (scenes, clouds, trajectory files) adds
# yaml-cpp and nlohmann, privately; flight (the receding-horizon flight loop through a map a
# sensor reveals) builds on io and the rooms below it. `room_check` (tests/room_check.py) fails
# on an include that goes against an arrow. flatlattice::flatlattice is all of them.

function(flatlattice_room name)
  cmake_parse_arguments(ROOM "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(flatlattice_${name} ${ROOM_SOURCES})
  add_library(flatlattice::${name} ALIAS flatlattice_${name})
  set_target_properties(flatlattice_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON
    ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  target_include_directories(flatlattice_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(flatlattice_${name} PUBLIC ${ROOM_PUBLIC} PRIVATE ${ROOM_PRIVATE}
    $<BUILD_INTERFACE:flatlattice_warnings>)
  target_compile_features(flatlattice_${name} PUBLIC cxx_std_17)
  install(TARGETS flatlattice_${name} EXPORT flatlattice-${name}-targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT flatlattice-${name}-targets NAMESPACE flatlattice:: DESTINATION ${FLATLATTICE_CMAKE_DIR})
endfunction()

flatlattice_room(core
  SOURCES core/ControlSet.cpp core/Flatness.cpp core/FlightLimits.cpp core/Lqmt.cpp core/Polynomial.cpp
          core/Primitive.cpp core/Trajectory.cpp
  PUBLIC Eigen3::Eigen)
flatlattice_room(ompl
  SOURCES ompl/ControlEffortObjective.cpp ompl/FlatGoal.cpp ompl/FlatStatePropagator.cpp ompl/FlatStateSpace.cpp
          ompl/OmplPaths.cpp
  PUBLIC flatlattice_core ompl::ompl)
flatlattice_room(planner
  SOURCES planner/GoalShot.cpp planner/HopField.cpp planner/LatticePlanner.cpp planner/LatticeSearch.cpp
          planner/PlannerParameters.cpp
  PUBLIC flatlattice_ompl)
flatlattice_room(collision
  SOURCES collision/Body.cpp collision/DistanceTransform.cpp collision/EllipsoidValidityChecker.cpp
          collision/FclObstacles.cpp collision/GridValidityChecker.cpp collision/Obstacles.cpp
          collision/OccupancyGrid.cpp collision/PointCloudObstacles.cpp
  PUBLIC flatlattice_ompl
  PRIVATE fcl octomap assimp::assimp nanoflann::nanoflann yaml-cpp)
flatlattice_room(io
  SOURCES io/PointCloudIO.cpp io/Scene.cpp io/TrajectoryIO.cpp
  PUBLIC flatlattice_collision flatlattice_planner
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp)
flatlattice_room(flight
  SOURCES flight/FlightLoop.cpp
  PUBLIC flatlattice_io)

add_library(flatlattice INTERFACE)
add_library(flatlattice::flatlattice ALIAS flatlattice)
target_link_libraries(flatlattice INTERFACE flatlattice_core flatlattice_ompl flatlattice_planner
  flatlattice_collision flatlattice_io flatlattice_flight)
install(TARGETS flatlattice EXPORT flatlattice-targets)
install(EXPORT flatlattice-targets NAMESPACE flatlattice:: DESTINATION ${FLATLATTICE_CMAKE_DIR})
