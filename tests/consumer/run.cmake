# Installs the build into a scratch prefix, then configures, builds and runs the consumer
# project against it. Fails on the first step that fails.
# The consumer is configured with the installed prefix and OMPL_PREFIX (the prefix of the OMPL
# flatlattice was configured with) and must be compiled against OMPL_VERSION and run with
# OMPL_LIBRARY; configured with the installed prefix alone, the package must still find the OMPL
# recorded in flatlattice-config.cmake (OMPL_DIR), not another one on the system.
file(REMOVE_RECURSE ${WORK_DIR})
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test step failed (${rc}): ${ARGN}")
  endif()
endfunction()
step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
# (the OMPL prefix through the environment: a list in one argument would be split)
step(${CMAKE_COMMAND} -E env CMAKE_PREFIX_PATH=${OMPL_PREFIX}
     ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
     -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
step(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
execute_process(COMMAND ${WORK_DIR}/build/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer test step failed (${rc}): ${WORK_DIR}/build/consumer")
endif()

# the OMPL it was compiled against and the one it ran with are the configured one
string(REGEX MATCH "compiled against OMPL ([0-9.]+)" _ "${out}")
if(NOT CMAKE_MATCH_1 STREQUAL OMPL_VERSION)
  message(FATAL_ERROR "consumer compiled against OMPL '${CMAKE_MATCH_1}', flatlattice was configured with ${OMPL_VERSION}")
endif()
string(REGEX MATCH "running with ([^\n]+)" _ "${out}")
set(loaded "${CMAKE_MATCH_1}")
get_filename_component(loaded_real "${loaded}" REALPATH)
get_filename_component(expected_real "${OMPL_LIBRARY}" REALPATH)
if(NOT loaded_real STREQUAL expected_real)
  message(FATAL_ERROR "consumer ran with ${loaded} (${loaded_real}), flatlattice was configured with ${expected_real}")
endif()
message(STATUS "consumer: OMPL ${OMPL_VERSION} at compile time and ${loaded_real} at run time, as configured")

# without the OMPL prefix, find_package(flatlattice) still finds the OMPL it was built with
step(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build-recorded -G ${GENERATOR}
     -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
file(STRINGS ${WORK_DIR}/build-recorded/CMakeCache.txt found REGEX "^ompl_DIR:")
string(REGEX REPLACE "^ompl_DIR:[A-Z]*=" "" found "${found}")
get_filename_component(found_real "${found}" REALPATH)
get_filename_component(recorded_real "${OMPL_DIR}" REALPATH)
if(NOT found_real STREQUAL recorded_real)
  message(FATAL_ERROR "configured without the OMPL prefix, the consumer found OMPL in ${found_real}, "
    "not the recorded ${recorded_real}")
endif()
message(STATUS "consumer: without the OMPL prefix the package finds the recorded OMPL ${recorded_real}")

# The planner room alone (find_package(flatlattice COMPONENTS planner)): it solves, and neither its
# configuration nor its link line touches FCL, octomap, assimp, yaml-cpp or nlohmann.
step(${CMAKE_COMMAND} -E env CMAKE_PREFIX_PATH=${OMPL_PREFIX}
     ${CMAKE_COMMAND} -S ${SOURCE_DIR}/planner -B ${WORK_DIR}/build-planner -G ${GENERATOR}
     -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
step(${CMAKE_COMMAND} --build ${WORK_DIR}/build-planner)
step(${WORK_DIR}/build-planner/planner_consumer)
file(STRINGS ${WORK_DIR}/build-planner/CMakeCache.txt searched REGEX "^(fcl|octomap|assimp|yaml-cpp|nlohmann_json)_DIR:")
if(searched)
  message(FATAL_ERROR "the planner-only consumer searched for ${searched}")
endif()
file(GLOB_RECURSE link_files ${WORK_DIR}/build-planner/*link.txt ${WORK_DIR}/build-planner/build.ninja)
foreach(f IN LISTS link_files)
  file(READ ${f} text)
  if(text MATCHES "(fcl|octomap|assimp|yaml-cpp|flatlattice_collision|flatlattice_io)")
    message(FATAL_ERROR "the planner-only consumer links ${CMAKE_MATCH_1} (${f})")
  endif()
endforeach()
if(NOT link_files)
  message(FATAL_ERROR "no link line found in ${WORK_DIR}/build-planner")
endif()
message(STATUS "consumer: the planner room alone solves without FCL, octomap, assimp, yaml-cpp or nlohmann")
