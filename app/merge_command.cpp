// `hrcsim merge`: joins the part files of a sharded run into what the unsharded run writes, byte
// for byte, after checking that the parts belong together: a sweep's CSV (`sweep --shard K/N`),
// the seeds.json report (`replicate --seeds N --shard K/N`), a plan's CSV (`plan --shard K/N`) or
// a sensitivity analysis' CSV or JSON (`sensitivity --shard K/N`), or the certificate's folder
// (`posterior --certify N --shard K/N`).
#include "app/context.hpp"
#include "common/atomic_file.hpp"
#include "jobs/merge_job.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace hrcsim::app {

namespace {

struct MergeOptions {
  std::vector<std::string> parts;
  std::string out;
};

void merge(const MergeOptions& o, Context& ctx) {
  if (!o.out.empty())
    check_writable(o.out);
  const lab::Merged merged = lab::merge_part_files(o.parts);
  for (const auto& w : merged.warnings)
    ctx.err << "hrcsim: warning: " << w << '\n';
  if (!merged.files.empty()) { // a folder: posterior --certify's
    if (o.out.empty())
      throw lab::OptionError("merge: the parts are of posterior --certify, which writes a folder: --out DIR is required");
    std::filesystem::create_directories(o.out);
    for (const auto& [name, text] : merged.files)
      write_file_atomically(o.out + "/" + name, text);
    ctx.out << "wrote " << o.out << "/{ranks.csv,ecdf.csv,coverage.csv,certificate.json}\n";
    return;
  }
  if (o.out.empty())
    ctx.out << merged.text;
  else
    write_file_atomically(o.out, merged.text);
}

} // namespace

void add_merge_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Join the parts of a sharded sweep, replicate --seeds, plan, sensitivity or posterior --certify into the unsharded output");
  cmd->footer("Example:\n  hrcsim merge part1.jsonl part2.jsonl --out sweep.csv\nOutput: the bytes the unsharded run would have written");
  cmd->add_option("parts", o->parts, "Part files written by sweep / replicate --seeds / plan / sensitivity / posterior --certify with --shard K/N --out PART")
      ->required();
  cmd->add_option("--out", o->out, "The merged CSV, JSON or seeds.json (default: stdout), or the certificate's folder");
  cmd->callback([o, &ctx] { merge(*o, ctx); });
}

} // namespace hrcsim::app
