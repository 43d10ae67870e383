cmake_minimum_required(VERSION 3.16)
project(flatlattice_planner_consumer LANGUAGES CXX)
# The planner alone: its own collision predicate, no FCL, octomap, assimp, yaml-cpp or nlohmann.
find_package(flatlattice 0.1 REQUIRED COMPONENTS planner)
if(TARGET flatlattice::collision OR TARGET flatlattice::io OR TARGET flatlattice::flatlattice)
  message(FATAL_ERROR "COMPONENTS planner loaded more than the planner and the rooms it builds on")
endif()
add_executable(planner_consumer main.cpp)
target_link_libraries(planner_consumer PRIVATE flatlattice::planner)
