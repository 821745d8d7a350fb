#include "jobs/parts.hpp"

#include "lab/job.hpp"


#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "common/text_file.hpp"

#include <set>
#include <sstream>

namespace hrcsim::lab {

using nlohmann::json;

namespace {
constexpr const char* format_name = "hrcsim-part/1";
}

std::vector<std::size_t> Shard::points(std::size_t total) const {
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(index - 1); i < total; i += static_cast<std::size_t>(count))
    out.push_back(i);
  return out;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  char slash = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> s.index >> slash >> s.count) || slash != '/' || (in >> extra) || s.count < 1 ||
      s.index < 1 || s.index > s.count)
    throw PartError("--shard: expected K/N with 1 <= K <= N, got '" + text + "'");
  return s;
}

Shard shard_option(const std::string& text, const std::string& out) {
  if (text.empty())
    return {};
  const Shard shard = parse_shard(text);
  if (out.empty())
    throw PartError("--shard needs --out: the shard's part file (hrcsim merge joins the parts)");
  return shard;
}

void write_part_header(std::ostream& out, const PartHeader& h) {
  out << json{{"format", format_name},
              {"hrcsim", provenance()}, // which build wrote it; not part of the identity
              {"identity", h.identity},
              {"shard", h.shard.index},
              {"shards", h.shard.count},
              {"points_total", h.points_total}}
             .dump()
      << '\n';
}

void write_part_point(std::ostream& out, std::size_t point, const std::string& rows) {
  out << json{{"point", point}, {"rows", rows}}.dump() << '\n';
  out.flush(); // a journal must hold every finished point if the process is killed next
}

void write_part_end(std::ostream& out, std::size_t points) {
  out << json{{"end", true}, {"points", points}}.dump() << '\n';
}

void write_part_file(const std::string& path, const PartHeader& header,
                     const std::map<std::size_t, std::string>& points) {
  AtomicFile part(path);
  write_part_header(part.stream(), header);
  for (const auto& [point, text] : points)
    write_part_point(part.stream(), point, text);
  write_part_end(part.stream(), points.size());
  part.commit();
}

Part read_part(const std::string& path, bool allow_truncated) {
  std::string problem;
  const auto text = read_text_file(path, "part file", problem);
  if (!text)
    throw PartError(path + ": " + problem);
  std::istringstream in(*text);
  Part part;
  part.source = path;
  std::string line;
  std::size_t number = 0;
  const auto fail = [&](const std::string& what) {
    throw PartError(path + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++number;
    const bool last = in.peek() == std::char_traits<char>::eof();
    const bool terminated = !in.eof(); // getline stopped at a newline
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      if (allow_truncated && last && !terminated)
        break; // the kill came mid-line
      fail("expected a JSON object (is this an hrcsim part file?)");
    }
    if (number == 1) {
      if (j.value("format", "") != format_name)
        fail(std::string("expected a part header with format \"") + format_name + "\"");
      try {
        part.header.identity = j.at("identity");
        part.header.shard.index = j.at("shard").get<int>();
        part.header.shard.count = j.at("shards").get<int>();
        part.header.points_total = j.at("points_total").get<std::size_t>();
      } catch (const json::exception&) {
        fail("part header lacks identity, shard, shards or points_total");
      }
      continue;
    }
    if (part.complete)
      fail("content after the end line");
    if (j.contains("end")) {
      part.complete = true;
      if (j.value("points", std::size_t{0}) != part.rows.size())
        fail("end line counts " + std::to_string(j.value("points", std::size_t{0})) +
             " points, the part has " + std::to_string(part.rows.size()));
      continue;
    }
    if (!j.contains("point") || !j.contains("rows") || !j["point"].is_number_unsigned() ||
        !j["rows"].is_string())
      fail("expected {\"point\": i, \"rows\": \"...\"}");
    const auto point = j["point"].get<std::size_t>();
    if (point >= part.header.points_total)
      fail("point " + std::to_string(point) + " is outside the grid of " +
           std::to_string(part.header.points_total));
    if (!part.rows.emplace(point, j["rows"].get<std::string>()).second)
      fail("point " + std::to_string(point) + " appears twice");
  }
  if (number == 0)
    throw PartError(path + ": empty part file");
  return part;
}

namespace {

// The first top-level identity field where two sweeps differ, for the message.
std::string first_difference(const json& a, const json& b) {
  // The telling differences first: the grid also changes the CSV header.
  for (const char* key : {"command", "seed", "seeds", "grid", "reps", "alpha", "scenario_hash"})
    if (a.value(key, json()) != b.value(key, json()))
      return key;
  for (const auto& [key, value] : a.items())
    if (!b.contains(key) || b[key] != value)
      return key;
  for (const auto& [key, value] : b.items())
    if (!a.contains(key))
      return key;
  return "?";
}

} // namespace

std::vector<std::string> join_parts(const std::vector<Part>& parts) {
  if (parts.empty())
    throw PartError("merge: no parts given");
  const Part& first = parts.front();
  std::map<int, const Part*> by_shard;
  std::map<std::size_t, const Part*> owner;
  for (const Part& p : parts) {
    if (p.header.identity != first.header.identity)
      throw PartError(p.source + ": belongs to a different run than " + first.source + " (" +
                      first_difference(first.header.identity, p.header.identity) + " differs)");
    if (p.header.shard.count != first.header.shard.count)
      throw PartError(p.source + ": is shard " + std::to_string(p.header.shard.index) + "/" +
                      std::to_string(p.header.shard.count) + ", but " + first.source + " is of " +
                      std::to_string(first.header.shard.count) + " shards");
    if (!p.complete)
      throw PartError(p.source + ": incomplete part (no end line): its run did not finish");
    if (auto [it, fresh] = by_shard.emplace(p.header.shard.index, &p); !fresh)
      throw PartError("merge: shard " + std::to_string(p.header.shard.index) + "/" +
                      std::to_string(p.header.shard.count) + " given twice: " + it->second->source +
                      " and " + p.source);
    for (const auto& [point, rows] : p.rows)
      if (auto [it, fresh] = owner.emplace(point, &p); !fresh)
        throw PartError("merge: point " + std::to_string(point) + " is in both " +
                        it->second->source + " and " + p.source);
  }
  std::vector<std::string> missing;
  for (int k = 1; k <= first.header.shard.count; ++k)
    if (!by_shard.count(k))
      missing.push_back(std::to_string(k) + "/" + std::to_string(first.header.shard.count));
  if (!missing.empty())
    throw PartError("merge: missing shard(s) " + join_names(missing, missing.size()));
  if (owner.size() != first.header.points_total)
    throw PartError("merge: the parts hold " + std::to_string(owner.size()) + " of " +
                    std::to_string(first.header.points_total) + " grid points");
  std::vector<std::string> texts;
  for (const auto& [point, part] : owner)
    texts.push_back(part->rows.at(point));
  return texts;
}

std::string merge_sweep_parts(const std::vector<Part>& parts) {
  const auto texts = join_parts(parts);
  std::string csv = parts.front().header.identity.at("csv_header").get<std::string>();
  for (const auto& t : texts)
    csv += t;
  return csv;
}

} // namespace hrcsim::lab
