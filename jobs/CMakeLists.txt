# The jobs: one per command (run's tables, analyze, replicate, sweep, calibrate, posterior,
# validate, plan, sensitivity, merge), with what long jobs share (the farm, shards and part files,
# journals) and what they write (tidy tables, JSON, the HTML reports). The CLI and the Python
# module call these and nothing below them but lab/job.hpp's errors and lab/limits.hpp's ranges.
# The code keeps the namespace hrcsim::lab: the split is of folders, libraries and include
# direction (the include_layers test holds lab/ to never include jobs/), not of names.
add_library(hrcsim_jobs STATIC
  tables.cpp parts.cpp seeds_report.cpp analysis_json.cpp analyze_job.cpp analysis_tables.cpp sweep_job.cpp
  replicate_job.cpp calibrate_job.cpp posterior_job.cpp validate_job.cpp journal.cpp sensitivity_job.cpp
  html_report.cpp plan_job.cpp farm.cpp merge_job.cpp certificate.cpp)
add_library(hrcsim::jobs ALIAS hrcsim_jobs)
target_include_directories(hrcsim_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrcsim_jobs PUBLIC hrcsim::lab PRIVATE Threads::Threads)
hrcsim_precompile(hrcsim_jobs <algorithm> <filesystem> <map> <memory> <sstream> <string> <vector> <nlohmann/json.hpp>)
