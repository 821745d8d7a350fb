# Small utilities both libraries use (stats must not depend on sim, so they live here).
add_library(hrcsim_common STATIC suggest.cpp format.cpp utf8.cpp text_file.cpp atomic_file.cpp)
target_include_directories(hrcsim_common PUBLIC ${PROJECT_SOURCE_DIR})
