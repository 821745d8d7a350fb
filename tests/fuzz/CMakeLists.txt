# Fuzz targets. In every build each target's entry point is linked with a replay driver and run by
# CTest over the seed corpus and every regression input. With HRCSIM_FUZZ (clang) the same entry
# points are also linked with libFuzzer; scripts/fuzz.sh builds and runs those.

set(HRCSIM_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

function(hrcsim_fuzz_target name source library)
  # The entry point is compiled once for both drivers.
  add_library(${name}_entry OBJECT ${source})
  hrcsim_fuzz_coverage(${name}_entry)
  target_link_libraries(${name}_entry PUBLIC ${library})
  add_executable(${name}_replay replay_main.cpp)
  target_link_libraries(${name}_replay PRIVATE ${name}_entry)
  add_test(NAME ${name}_replay
           COMMAND ${name}_replay ${HRCSIM_FUZZ_DIR}/corpus/${name} ${HRCSIM_FUZZ_DIR}/regressions/${name})
  if(HRCSIM_FUZZ)
    add_executable(fuzz_${name})
    target_link_libraries(fuzz_${name} PRIVATE ${name}_entry)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

hrcsim_fuzz_target(scenario scenario_fuzz.cpp hrcsim_sim)
hrcsim_fuzz_target(csv csv_fuzz.cpp hrcsim_stats)
