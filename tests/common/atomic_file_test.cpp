// Outputs appear complete or not at all: the temporary file lives beside the target, an error
// before commit() or during it leaves the previous file as it was and no temporary behind.

#include "common/atomic_file.hpp"

#include "../support/cli.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

using hrcsim::AtomicFile;
using hrcsim::OutputError;
using hrcsim::testing::fresh_dir;
using hrcsim::testing::slurp;

namespace {
std::size_t entries(const std::string& dir) {
  return static_cast<std::size_t>(
      std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator{}));
}
} // namespace

TEST(AtomicFile, AnErrorMidWriteLeavesThePreviousFileIntact) {
  const std::string dir = fresh_dir("atomic_mid");
  const std::string path = dir + "/results.csv";
  std::ofstream(path) << "previous\n";
  try {
    AtomicFile file(path);
    for (int i = 0; i < 100000; ++i) // ~1 MB, well past any stream buffer: bytes reach the disk
      file.stream() << "row," << i << '\n';
    file.stream().flush();
    EXPECT_EQ(entries(dir), 2u) << "the temporary file sits beside the target";
    EXPECT_EQ(slurp(path), "previous\n") << "the target is untouched while writing";
    throw std::runtime_error("simulated failure mid-write");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(slurp(path), "previous\n");
  EXPECT_EQ(entries(dir), 1u) << "no temporary file left";
}

TEST(AtomicFile, CommitReplacesTheFileWhole) {
  const std::string dir = fresh_dir("atomic_commit");
  const std::string path = dir + "/results.csv";
  std::ofstream(path) << "previous\n";
  AtomicFile file(path);
  file.stream() << "new\n";
  file.commit();
  EXPECT_EQ(slurp(path), "new\n");
  EXPECT_EQ(entries(dir), 1u);
}

TEST(AtomicFile, AFailedRenameIsAnErrorAndCleansUp) {
  const std::string dir = fresh_dir("atomic_rename");
  const std::string path = dir + "/results.csv";
  {
    AtomicFile file(path);
    file.stream() << "new\n";
    // Something takes the name meanwhile: a non-empty directory cannot be renamed over.
    std::filesystem::create_directories(path + "/inside");
    EXPECT_THROW(file.commit(), OutputError);
  }
  EXPECT_TRUE(std::filesystem::is_directory(path + "/inside"));
  EXPECT_EQ(entries(dir), 1u) << "no temporary file left";
}
