add_library(hrcsim_stats STATIC
  studentized_range.cpp long_table.cpp descriptive.cpp anova.cpp tukey_hsd.cpp analysis.cpp
  sobol_indices.cpp morris.cpp repeated_measures.cpp paired_tests.cpp
  between_subjects.cpp shapiro_wilk.cpp factorial_data.cpp factorial_anova.cpp
  two_groups.cpp marginal_means.cpp factorial_analysis.cpp shapley.cpp bounded_prior.cpp rank_ecdf.cpp)
add_library(hrcsim::stats ALIAS hrcsim_stats)
target_include_directories(hrcsim_stats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrcsim_stats PUBLIC hrcsim_common Boost::headers Eigen3::Eigen PRIVATE Threads::Threads)
hrcsim_precompile(hrcsim_stats <algorithm> <limits> <string> <vector> <Eigen/Dense>
                  <boost/math/distributions/normal.hpp> <boost/math/distributions/students_t.hpp>)
