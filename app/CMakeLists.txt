# The CLI: option definitions, option-to-struct translation and the writers of text; every job
# it runs is in jobs/. Everything but main() is a library, so tests drive the CLI in-process.
add_library(hrcsim_cli STATIC
  cli.cpp scenario_options.cpp analysis_report.cpp progress.cpp interrupt.cpp terminal_job.cpp
  run_command.cpp analyze_command.cpp srange_command.cpp replicate_command.cpp
  calibrate_command.cpp posterior_command.cpp validate_command.cpp plan_command.cpp sweep_command.cpp merge_command.cpp bench_command.cpp
  sensitivity_command.cpp scenario_command.cpp)
target_include_directories(hrcsim_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrcsim_cli PUBLIC hrcsim::jobs CLI11::CLI11)
hrcsim_precompile(hrcsim_cli <memory> <sstream> <string> <vector> <CLI/CLI.hpp> <nlohmann/json.hpp>)

add_executable(hrcsim main.cpp)
target_link_libraries(hrcsim PRIVATE hrcsim_cli)
# The computing libraries' objects before the archives: their copies of shared templates win
# over the glue layers' (see hrcsim_computing_objects).
target_sources(hrcsim PRIVATE ${hrcsim_computing_objects})

# The same program with lab::Cluster's MPI backend linked in, to run under mpirun or srun.
if(HRCSIM_MPI)
  add_executable(hrcsim-mpi main.cpp ${hrcsim_computing_objects})
  target_link_libraries(hrcsim-mpi PRIVATE hrcsim_cli hrcsim_cluster_mpi)
endif()
