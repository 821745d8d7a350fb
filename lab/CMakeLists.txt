# The experiment layer: studies as rows, the paper's claims, replication, the sweep engine,
# calibration, the priors, ABC and the posterior's verdict; and what every job shares with it and
# with its callers (job.hpp: errors, progress and cancellation, exit codes; the option limits; the
# random streams; the MPI world the ABC sampler farms its proposals over). The jobs that run these
# for the CLI and the Python module are one floor up, in jobs/.
add_library(hrcsim_lab STATIC
  experiment.cpp paper_claims.cpp replication.cpp sweep.cpp calibration.cpp cluster.cpp job.cpp
  abc.cpp unit_farm.cpp posterior_verdict.cpp particles.cpp study_summary.cpp priors.cpp limits.cpp)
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
