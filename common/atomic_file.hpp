// Output helpers shared by every command: numbers in a fixed, portable text form and files that
// appear complete or not at all (written to a temporary file in the same directory, renamed).
#pragma once

#include "common/format.hpp"

#include <fstream>
#include <stdexcept>
#include <string>

namespace hrcsim {

using hrcsim::format_number;

/// An output that cannot be written (missing or read-only directory, full disk).
class OutputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Throws OutputError unless a file can be created at `path` (its directory exists and is
/// writable). Called before any simulation so a bad path fails in milliseconds.
void check_writable(const std::string& path);

/// A file written under a temporary name and renamed over `path` by commit(). If commit() is
/// never reached (an error, an interrupt), the temporary file is removed and any existing file
/// at `path` is left untouched.
class AtomicFile {
public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  void commit();

private:
  std::string path_;
  std::string temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// A job's output folder, made (with its parents) when missing and checked writable for `probe`
/// (a file name in it) before any work, so a bad path fails in milliseconds. discard() removes the
/// folder again if this made it and it is still empty: an interrupted job leaves nothing at its
/// --out that looks like output. A folder that existed before is never removed.
class OutputFolder {
public:
  OutputFolder(std::string dir, const std::string& probe);
  void discard() const;

private:
  std::string dir_;
  bool made_ = false;
};

/// Writes `text` to `path` atomically.
void write_file_atomically(const std::string& path, const std::string& text);

} // namespace hrcsim
