add_library(hrcsim_stats STATIC studentized_range.cpp)
add_library(hrcsim::stats ALIAS hrcsim_stats)
target_include_directories(hrcsim_stats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrcsim_stats PUBLIC Boost::headers Eigen3::Eigen)
