#include "common/atomic_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <unistd.h>

namespace hrcsim {

namespace {
std::filesystem::path directory_of(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  return dir.empty() ? std::filesystem::path(".") : dir;
}
} // namespace

void check_writable(const std::string& path) {
  const auto dir = directory_of(path);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw OutputError(path + ": cannot write: " +
                      (std::filesystem::exists(dir, ec) ? dir.string() + " is not a directory"
                                                        : "directory " + dir.string() + " does not exist"));
  if (::access(dir.c_str(), W_OK) != 0)
    throw OutputError(path + ": cannot write: directory " + dir.string() + " is not writable");
  if (std::filesystem::is_directory(path, ec))
    throw OutputError(path + ": cannot write: it is a directory");
}

OutputFolder::OutputFolder(std::string dir, const std::string& probe) : dir_(std::move(dir)) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir_, ec))
    made_ = std::filesystem::create_directories(dir_, ec);
  check_writable(dir_ + "/" + probe);
}

void OutputFolder::discard() const {
  std::error_code ec;
  if (made_ && std::filesystem::is_empty(dir_, ec))
    std::filesystem::remove(dir_, ec);
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  check_writable(path_);
  temp_ = path_ + ".tmp." + std::to_string(::getpid());
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_)
    throw OutputError(path_ + ": cannot create temporary file " + temp_);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_)
    throw OutputError(path_ + ": write failed (disk full?)");
  out_.close();
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec)
    throw OutputError(path_ + ": cannot rename temporary file into place: " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  file.stream() << text;
  file.commit();
}

} // namespace hrcsim
