#include "jobs/journal.hpp"

#include "common/atomic_file.hpp"

#include <filesystem>
#include <sstream>

namespace hrcsim::lab {

std::string journal_path_of(const std::string& out_dir) {
  if (out_dir.empty())
    return "";
  std::filesystem::path p(out_dir);
  if (!p.has_filename())
    p = p.parent_path();
  return p.string() + ".journal";
}

std::string earlier_journal_text(const std::string& path, bool resume, const JobControl& control) {
  if (path.empty() || !std::filesystem::exists(path))
    return "";
  if (!resume) {
    if (control.warning)
      control.warning(path + ": discarding the journal of an earlier run (--resume would continue it)");
    return "";
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Journal::Journal(std::string path, nlohmann::json fingerprint, const std::string& earlier, const std::string& what)
    : path_(std::move(path)), fingerprint_(std::move(fingerprint)) {
  std::istringstream in(earlier);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded())
      break; // the line a kill cut off, and anything after it
    if (first) {
      if (!j.contains("fingerprint") || j["fingerprint"] != fingerprint_)
        throw PartError(path_ + ": the journal belongs to a different " + what +
                        " (scenario, targets, priors or sampler options); remove it or run without --resume");
      first = false;
      continue;
    }
    if (j.contains("stage") && j.contains("result"))
      done_[j["stage"].get<std::string>()] = j;
  }
}

const nlohmann::json* Journal::finished(const std::string& stage) const {
  const auto it = done_.find(stage);
  return it == done_.end() ? nullptr : &it->second;
}

void Journal::record(const std::string& stage, const nlohmann::json& result) {
  const nlohmann::json line = {{"stage", stage}, {"result", result}, {"hrcsim", provenance()}};
  if (!path_.empty()) {
    if (!out_.is_open()) {
      // A fresh journal starts with its fingerprint and whatever a resumed one held.
      std::ostringstream s;
      s << nlohmann::json{{"fingerprint", fingerprint_}}.dump() << '\n';
      for (const auto& [name, done] : done_)
        s << done.dump() << '\n';
      write_file_atomically(path_, s.str());
      out_.open(path_, std::ios::binary | std::ios::app);
    }
    out_ << line.dump() << '\n';
    out_.flush();
  }
  done_[stage] = line;
}

void Journal::mark_resumed(const std::string& stage) {
  const nlohmann::json made_by = done_.at(stage).value("hrcsim", nlohmann::json());
  if (made_by != provenance())
    resumed_.push_back({{"stage", stage}, {"hrcsim", made_by}});
}

void Journal::remove() {
  out_.close();
  if (!path_.empty()) {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
}

} // namespace hrcsim::lab
