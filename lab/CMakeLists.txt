# The experiment layer: studies as rows and long tables, the paper's claims, replication, sweeps,
# calibration and benchmarks, and the jobs that run them (shards, journals, MPI) for the CLI and
# the Python module alike.
add_library(hrcsim_lab STATIC
  experiment.cpp paper_claims.cpp replication.cpp sweep.cpp calibration.cpp
  tables.cpp parts.cpp cluster.cpp seeds_report.cpp job.cpp analysis_json.cpp analyze_job.cpp analysis_tables.cpp
  sweep_job.cpp replicate_job.cpp calibrate_job.cpp abc.cpp posterior_job.cpp posterior_verdict.cpp particles.cpp validate_job.cpp journal.cpp
  study_summary.cpp sensitivity_job.cpp html_report.cpp priors.cpp plan_job.cpp farm.cpp merge_job.cpp certificate.cpp limits.cpp)
# Where the installed program finds the shipped files, relative to its own folder (the layout of
# the install rules in the top-level CMakeLists.txt; the same under any --prefix).
file(RELATIVE_PATH hrcsim_install_data_relative /prefix/${CMAKE_INSTALL_BINDIR}
     /prefix/${CMAKE_INSTALL_DATADIR}/hrcsim)
target_compile_definitions(hrcsim_lab PRIVATE HRCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           HRCSIM_INSTALL_DATA_RELATIVE="${hrcsim_install_data_relative}")
add_library(hrcsim::lab ALIAS hrcsim_lab)
target_include_directories(hrcsim_lab PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrcsim_lab PUBLIC hrcsim::sim hrcsim::stats PRIVATE NLopt::nlopt Threads::Threads)
hrcsim_precompile(hrcsim_lab <algorithm> <filesystem> <map> <memory> <sstream> <string> <vector> <nlohmann/json.hpp>)
# The MPI backend of lab::Cluster, linked into hrcsim-mpi only (app/CMakeLists.txt): every other
# object is the plain build's, so adding MPI to a build compiles this file and main.cpp.
if(HRCSIM_MPI)
  add_library(hrcsim_cluster_mpi OBJECT cluster_mpi.cpp)
  target_link_libraries(hrcsim_cluster_mpi PUBLIC hrcsim_lab Boost::mpi Boost::serialization MPI::MPI_CXX)
endif()
