add_library(hrcsim_stats INTERFACE)
add_library(hrcsim::stats ALIAS hrcsim_stats)
