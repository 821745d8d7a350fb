# Small utilities both libraries use (stats must not depend on sim, so they live here).
# The source commit is written at every build by a script (an always-run target), since it
# changes without CMake being re-run; the file is rewritten only when the commit changes.
set(source_commit_cpp ${CMAKE_CURRENT_BINARY_DIR}/source_commit.cpp)
add_custom_target(hrcsim_source_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${source_commit_cpp}
          -P ${PROJECT_SOURCE_DIR}/cmake/write_source_commit.cmake
  BYPRODUCTS ${source_commit_cpp}
  COMMENT "Recording the source commit")
add_library(hrcsim_common STATIC suggest.cpp format.cpp utf8.cpp text_file.cpp atomic_file.cpp
  version.cpp sha256.cpp ${source_commit_cpp})
add_dependencies(hrcsim_common hrcsim_source_commit)
target_include_directories(hrcsim_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(hrcsim_common PRIVATE HRCSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hrcsim_common PRIVATE OpenSSL::Crypto)
