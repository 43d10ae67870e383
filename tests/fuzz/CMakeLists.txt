# Fuzz targets for the readers of untrusted files: scenes and occupancy maps, point clouds,
# trajectories, meshes and OctoMaps. With FLATLATTICE_FUZZ (clang) they are libFuzzer programs and
# `fuzz_NAME` tests fuzz for FLATLATTICE_FUZZ_SECONDS each, starting from corpus/NAME; otherwise
# driver.cpp gives them a main() that replays inputs. Either way `fuzz_replay_NAME` runs the seed
# corpus and every regression (regressions/NAME: inputs that once crashed) once, as an ordinary test.
set(FLATLATTICE_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz target runs in the fuzz tests")
# A fixed seed, so that a run that finds something can be run again (only the number of inputs a
# run reaches in its time varies with the machine's speed).
set(FLATLATTICE_FUZZ_SEED 1 CACHE STRING "libFuzzer's -seed in the fuzz tests")
foreach(name IN ITEMS scene point_cloud trajectory mesh)
  if(FLATLATTICE_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-${name})
    file(MAKE_DIRECTORY ${work})
    # new inputs go to the build tree's corpus; -timeout: one input taking 10 s is a hang
    add_test(NAME fuzz_${name}
      COMMAND fuzz_${name} -seed=${FLATLATTICE_FUZZ_SEED} -max_total_time=${FLATLATTICE_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
              -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz)
    set(replay -runs=0)
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp driver.cpp)
    set(replay)
  endif()
  target_link_libraries(fuzz_${name} PRIVATE flatlattice::flatlattice flatlattice_warnings)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME fuzz_replay_${name}
    COMMAND fuzz_${name} ${replay} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
            ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS unit)
endforeach()
