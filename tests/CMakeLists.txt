include(GoogleTest)

# The test executables hold assertions and fixtures; the code they test is the libraries', compiled
# with the build's own flags, so the tests are compiled unoptimised (HRCSIM_TEST_FLAGS, -O0 by
# default; -DHRCSIM_TEST_FLAGS= gives them the build's flags): a clean build took 235 s against
# 331 s (2 cores, Ninja, side by side); under clang's sanitizers one test batch compiles in 17 s
# at -O0 against 42 s at -O1.
#
# Where a test and a library instantiate the same template or inline function (nlohmann-json,
# Eigen, std::string), the linker keeps the first copy it meets and drops the rest. Linked the
# usual way (the test's objects, then the libraries' archives) that first copy was the test's
# unoptimised one, so the library ran partly at -O0: the plain suite took 58 s against 51 s, and
# under the sanitizers 312 s against 142 s. So each test executable is linked from the libraries'
# objects first and its own objects after them: the library's optimised copies win, and the code
# the tests run is the code that ships.
# (hrcsim_library_objects, from the top-level CMakeLists.txt, lists them in the order that keeps
# the copies compiled with the build's flags.)
set(HRCSIM_TEST_FLAGS "-O0" CACHE STRING "Extra compile flags for the GoogleTest executables")
separate_arguments(hrcsim_test_options NATIVE_COMMAND "${HRCSIM_TEST_FLAGS}")

function(hrcsim_test name)
  add_library(${name}_code OBJECT ${ARGN})
  target_compile_options(${name}_code PRIVATE ${hrcsim_test_options})
  target_link_libraries(${name}_code PUBLIC hrcsim_cli GTest::gtest_main)
  target_compile_definitions(${name}_code PRIVATE HRCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # One precompiled header for every test target (their flags are the same): five copies of it
  # took 40 s of a clean build's compile time.
  if(NOT hrcsim_test_pch_owner)
    hrcsim_precompile(${name}_code <fstream> <sstream> <string> <vector> <gtest/gtest.h> <nlohmann/json.hpp>)
    set(hrcsim_test_pch_owner ${name}_code PARENT_SCOPE)
  elseif(HRCSIM_PCH)
    target_precompile_headers(${name}_code REUSE_FROM ${hrcsim_test_pch_owner})
  endif()
  add_executable(${name} ${hrcsim_library_objects} $<TARGET_OBJECTS:${name}_code>)
  set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
  # The archives after the objects add nothing the objects define; they bring the libraries'
  # own dependencies (Boost, NLopt, OpenSSL, GoogleTest's main) onto the link line.
  target_link_libraries(${name} PRIVATE hrcsim_cli GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

hrcsim_test(sim_tests
  sim/simulation_test.cpp sim/scenario_test.cpp sim/policies_test.cpp sim/work_cell_test.cpp
  sim/study_test.cpp sim/fluency_test.cpp sim/random_test.cpp sim/fast_path_test.cpp)
# lab/ and jobs/ in one executable: the job tests drive the science through its jobs, and one
# link is cheaper than two.
hrcsim_test(lab_tests lab/profile_interval_test.cpp lab/replication_test.cpp lab/sweep_test.cpp lab/abc_test.cpp
  lab/streams_test.cpp lab/posterior_verdict_test.cpp lab/priors_test.cpp lab/limits_test.cpp
  jobs/tables_test.cpp jobs/posterior_test.cpp jobs/sensitivity_test.cpp jobs/validate_test.cpp jobs/plan_test.cpp
  jobs/certificate_test.cpp jobs/farm_test.cpp jobs/calibrate_test.cpp)
hrcsim_test(app_tests app/run_command_test.cpp app/analyze_command_test.cpp app/analyze_real_data_test.cpp
  app/replicate_command_test.cpp app/sweep_command_test.cpp app/bad_input_test.cpp
  app/scenario_command_test.cpp app/analyze_factorial_test.cpp)
hrcsim_test(common_tests common/utf8_test.cpp common/atomic_file_test.cpp common/sha256_test.cpp)
hrcsim_test(stats_tests stats/studentized_range_test.cpp stats/anova_tukey_test.cpp stats/sobol_indices_test.cpp stats/morris_test.cpp
  stats/long_table_test.cpp stats/repeated_measures_test.cpp
  stats/between_subjects_test.cpp stats/factorial_test.cpp stats/descriptive_test.cpp stats/shapley_test.cpp
  stats/bounded_prior_test.cpp stats/rank_ecdf_test.cpp)

add_subdirectory(fuzz)

# Shell-level checks of files, bytes and numbers (the plots drawn, a SIGKILLed job resumed, the
# quoted figures, the SimPy means, the installed tree moved): the plain build runs them; under the
# sanitizers they would re-run code the unit tests already cover there, for about 90 s of CI.
if(NOT HRCSIM_SANITIZE)
  # The plotting scripts, end to end on real hrcsim output.
  add_test(NAME plot_scripts
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/plots_test.sh $<TARGET_FILE:hrcsim>
                   ${PROJECT_SOURCE_DIR})

  # Sweep, plan, sensitivity and replicate --seeds, each killed with SIGKILL and resumed: the
  # uninterrupted bytes.
  add_test(NAME resume_after_kill
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/resume_after_kill_test.sh $<TARGET_FILE:hrcsim>)

  # The figures README.md and docs/ quote from the program, against a fresh run (and, to show the
  # check can fail, each checked passage with one figure changed). Numbers, which the sanitizers
  # do not change: under them it reran `replicate` four times (33 s), as golden_cli does there.
  add_test(NAME docs_figures
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_docs.py --hrcsim $<TARGET_FILE:hrcsim>
                   --self-test)

  # The same model written independently in SimPy must give the same mean assembly times.
  add_test(NAME simpy_crosscheck
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/simpy_crosscheck.py
                   $<TARGET_FILE:hrcsim> ${PROJECT_SOURCE_DIR})

  # `cmake --install` into a prefix, the prefix moved, hrcsim run from / on the installed files.
  add_test(NAME install_and_move
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/install_test.sh ${CMAKE_BINARY_DIR})

  set_tests_properties(docs_figures PROPERTIES COST 100)
  set_tests_properties(resume_after_kill PROPERTIES COST 25)
  set_tests_properties(plot_scripts PROPERTIES COST 12)
  set_tests_properties(simpy_crosscheck PROPERTIES COST 6)
endif()

# The Slurm job-array script, its tasks run by hand, merged: the unsharded bytes.
add_test(NAME slurm_array
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/slurm_array_test.sh $<TARGET_FILE:hrcsim>
                 ${PROJECT_SOURCE_DIR})

# Every README command's output bytes on the default seed, against the committed golden files.
add_test(NAME golden_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_test.sh $<TARGET_FILE:hrcsim>)
# A fresh clone has no timing history (Testing/Temporary/CTestCostData.txt), so ctest -j would
# start these long script tests in file order, near the end, and wait for them alone (the
# fresh-clone run of 63d28dd: docs_figures, 74 s, started 529th of 536). A COST, their seconds
# here, starts them first.
set_tests_properties(golden_cli PROPERTIES COST 15)

# The README's Layout table against every library include: no folder includes one above it.
add_test(NAME include_layers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/include_layers_test.py ${PROJECT_SOURCE_DIR})

