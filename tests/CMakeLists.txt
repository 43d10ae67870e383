find_package(GTest REQUIRED)
include(GoogleTest)

# The unit tests mirror the rooms of src/ (tests/ROOM/test_CLASS.cpp); support/ tests the
# benchmarks' oracle (benchmarks/support), system/ the whole planner under it. Internal headers come from src/.
set(FLATLATTICE_UNIT_TESTS
  core/test_control_set
  core/test_flatness
  core/test_flight_limits
  core/test_hash_index
  core/test_large_allocator
  core/test_lqmt
  core/test_polynomial
  core/test_primitive
  core/test_trajectory
  ompl/test_control_effort_objective
  ompl/test_flat_goal
  ompl/test_flat_state_space
  ompl/test_ompl_paths
  planner/test_goal_shot
  planner/test_hop_field
  planner/test_lattice_planner
  planner/test_open_list
  planner/test_planner_parameters
  collision/test_body
  collision/test_distance_transform
  collision/test_ellipsoid_checker
  collision/test_fcl_obstacles
  collision/test_grid_validity_checker
  collision/test_occupancy_grid
  collision/test_point_cloud
  collision/test_slot
  io/test_point_cloud_io
  io/test_scene
  io/test_trajectory_io
  flight/test_flight_loop
  support/test_motion_metrics
  system/test_reliability
  system/test_yaw_planning
)
foreach(path IN LISTS FLATLATTICE_UNIT_TESTS)
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cpp)
  target_link_libraries(${name} PRIVATE flatlattice::flatlattice GTest::gtest_main flatlattice_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # test data lives in the clone: examples/scenes (the authors' files in mpl/ with their licence)
  target_compile_definitions(${name} PRIVATE FLATLATTICE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endforeach()
target_link_libraries(test_fcl_obstacles PRIVATE octomap assimp::assimp)  # its own OctoMap; assimp, the OBJ oracle
target_link_libraries(test_flight_loop PRIVATE octomap)  # it writes the OctoMaps it flies through
foreach(name test_motion_metrics test_reliability test_ellipsoid_checker test_flight_loop test_yaw_planning)  # benchmarks/support
  target_link_libraries(${name} PRIVATE flatlattice_bench_support)
endforeach()

# The committed LQMT table must be what the sympy derivation produces.
find_program(FLATLATTICE_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(FLATLATTICE_DEBIAN_PYTHON)
  add_test(NAME lqmt_derivation
    COMMAND ${FLATLATTICE_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/doc/derivations/lqmt.py
            --check ${PROJECT_SOURCE_DIR}/src/core/LqmtTable.inc)
  set_tests_properties(lqmt_derivation PROPERTIES LABELS derivation)
endif()

# No room includes one it must not (src/CMakeLists.txt draws the arrows); the check's self-test
# proves it fails on a core file that includes OMPL, among others.
if(FLATLATTICE_DEBIAN_PYTHON)
  add_test(NAME room_check COMMAND ${FLATLATTICE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/room_check.py ${PROJECT_SOURCE_DIR})
  add_test(NAME room_check_self_test COMMAND ${FLATLATTICE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/room_check.py --self-test)
  set_tests_properties(room_check room_check_self_test PROPERTIES LABELS rooms)
endif()

# The clone needs nothing beside it, and installed binaries hold no path of this machine's tree.
add_test(NAME standalone_clone
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/standalone_check.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} "${CMAKE_BUILD_TYPE}")
set_tests_properties(standalone_clone PROPERTIES LABELS standalone)

# find_package(flatlattice) works from an installed copy.
add_test(NAME consumer_project
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer-test
    -DGENERATOR=${CMAKE_GENERATOR}
    -DOMPL_PREFIX=${FLATLATTICE_OMPL_PREFIX}
    -DOMPL_DIR=${FLATLATTICE_OMPL_DIR}
    -DOMPL_VERSION=${FLATLATTICE_OMPL_VERSION}
    -DOMPL_LIBRARY=${FLATLATTICE_OMPL_LIBRARY}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_project PROPERTIES LABELS install)

# Every test uses the OMPL configured (FLATLATTICE_OMPL_*, cmake/FlatlatticeOmpl.cmake) and no
# other: the compatibility header's checks, compiled against its headers and run with its library,
# and ldd on the tools and a unit test.
add_executable(test_ompl_compat ompl/test_ompl_compat.cpp)
target_link_libraries(test_ompl_compat PRIVATE flatlattice::ompl GTest::gtest_main flatlattice_warnings)
target_include_directories(test_ompl_compat PRIVATE ${PROJECT_SOURCE_DIR}/src)  # internal OmplCompat.h
target_compile_definitions(test_ompl_compat PRIVATE
  FLATLATTICE_EXPECTED_OMPL_VERSION="${FLATLATTICE_OMPL_VERSION}"
  FLATLATTICE_EXPECTED_OMPL_LIBRARY="${FLATLATTICE_OMPL_LIBRARY}")
set_target_properties(test_ompl_compat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(test_ompl_compat DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
set(FLATLATTICE_OMPL_LINKED $<TARGET_FILE:test_lattice_planner>)
foreach(tool flatlattice-plan flatlattice-quadrotor flatlattice-benchmark flatlattice-corridor)
  if(TARGET ${tool})
    list(APPEND FLATLATTICE_OMPL_LINKED $<TARGET_FILE:${tool}>)
  endif()
endforeach()
add_test(NAME ompl_linkage
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ompl_linkage.sh ${FLATLATTICE_OMPL_LIBRARY} ${FLATLATTICE_OMPL_LINKED})
set_tests_properties(ompl_linkage PROPERTIES LABELS ompl)

# The command end to end on every bundled scene, bad input and a scene without a solution.
if(FLATLATTICE_BUILD_EXAMPLES)
  add_test(NAME plan_command
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plan_command.sh ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(plan_command PROPERTIES LABELS command)
  # the flight loop's command: outputs, a goal revealed in collision, bad input, SIGINT
  add_test(NAME fly_command
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fly_command.sh ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(fly_command PROPERTIES LABELS command)
  # the interactive page renders in a real headless browser (Debian's chromium)
  add_test(NAME view_page COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/view_page.sh ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(view_page PROPERTIES LABELS command)
endif()

# The quadrotor program of the README plans through its wall; the README's C++ blocks are excerpts
# of it, so they compile and run as shown.
if(FLATLATTICE_BUILD_EXAMPLES)
  add_test(NAME quadrotor_example COMMAND ${PROJECT_BINARY_DIR}/bin/flatlattice-quadrotor)
  set_tests_properties(quadrotor_example PROPERTIES LABELS command
    PASS_REGULAR_EXPRESSION "[0-9]+ primitives, [0-9.]+ s, effort")
  if(FLATLATTICE_DEBIAN_PYTHON)
    add_test(NAME readme_excerpts
      COMMAND ${FLATLATTICE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/readme_excerpts.py
              ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/examples/quadrotor.cpp)
    set_tests_properties(readme_excerpts PROPERTIES LABELS command)
  endif()
endif()

# flatlattice-benchmark: a quick campaign on one scene, its logs through OMPL's statistics script.
if(FLATLATTICE_BUILD_BENCHMARKS)  # ompl_benchmark_statistics: scripts/install-deps (ompl-demos)
  add_test(NAME benchmark_command
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/benchmark_command.sh ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(benchmark_command PROPERTIES LABELS command)
endif()

add_subdirectory(fuzz)
