# The discrete-event engine and the work-cell model: scenarios, random streams, pacing policies,
# the work cell, the study's subjects and rounds, fluency metrics and timelines.
add_library(hrcsim_sim STATIC
  simulation.cpp scenario.cpp random.cpp pacing_policy.cpp timing_policy.cpp
  sensor_policy.cpp adaptive_policy.cpp work_cell.cpp study.cpp fluency.cpp timeline.cpp json_text.cpp benchmark.cpp
  key_prose.cpp)
add_library(hrcsim::sim ALIAS hrcsim_sim)
target_include_directories(hrcsim_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrcsim_sim PUBLIC hrcsim_common nlohmann_json::nlohmann_json Boost::headers Random123::Random123 PRIVATE Threads::Threads)
hrcsim_precompile(hrcsim_sim <algorithm> <map> <string> <vector> <nlohmann/json.hpp>)
