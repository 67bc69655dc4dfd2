// declash info: what a file holds, validated.

#include <cstdio>
#include <memory>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/number_text.hpp"
#include "engine/skeleton.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/provenance.hpp"

namespace declash::cli {
namespace {

constexpr std::size_t kClipsShown = 20;

struct InfoOptions {
  std::string path;
  bool all = false;    // every clip, not the first kClipsShown
  bool quiet = false;  // info's listing is its output; --quiet silences log lines only
  std::string log_level = "info";
};

// what made the file (command, method, every parameter, input) and, for check and repair outputs, the
// headline statistics
void print_provenance(const std::string& path) {
  const io::Provenance provenance = io::read_provenance(path);
  if (provenance.attributes.empty()) return;
  std::printf("  provenance  %s\n", provenance.command().c_str());
  for (const io::ProvenanceAttribute& a : provenance.attributes)
    if (a.name != "command") std::printf("    %-24s %s\n", a.name.c_str(), a.text.c_str());
  const io::StatsTotals totals = io::read_stats_totals(path);
  if (totals.counts.empty()) return;
  const std::int64_t frames = totals.count("frames");
  auto share = [&](std::int64_t n) {
    char text[64];
    std::snprintf(text, sizeof text, "%lld (%.2f %%)", static_cast<long long>(n),
                  frames > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(frames) : 0.0);
    return std::string(text);
  };
  std::printf("  statistics  %lld frames, colliding before %s", static_cast<long long>(frames),
              share(totals.count("colliding_before")).c_str());
  if (provenance.is_repair())
    std::printf(", after %s\n              repaired %lld, reduced %lld, unchanged %lld, smoothed %lld, invalid %lld",
                share(totals.count("colliding_after")).c_str(), static_cast<long long>(totals.count("repaired")),
                static_cast<long long>(totals.count("reduced")), static_cast<long long>(totals.count("unchanged")),
                static_cast<long long>(totals.count("smoothed")), static_cast<long long>(totals.count("invalid")));
  std::printf("\n");
}

void print_info(const InfoOptions& o) {
  const std::string& path = o.path;
  io::preflight_hdf5_input(path);
  io::Hdf5Reader reader(path);  // validates the whole layout
  const engine::MotionHeader& h = reader.header();
  const io::FrameLayout& layout = reader.layout();
  std::printf("%s: declash.motion v1, quat_order %s\n", path.c_str(), io::quat_order_name(reader.quat_order()));
  std::printf("  frames      %lld in %s\n", static_cast<long long>(h.num_frames),
              count_noun(static_cast<long long>(h.clips.size()), "clip").c_str());
  std::printf("  storage     chunks of %lld frames, %s\n", static_cast<long long>(layout.chunk_frames),
              layout.gzip_level < 0 ? "uncompressed"
                                    : ("gzip " + std::to_string(layout.gzip_level) + (layout.shuffle ? " + shuffle" : ""))
                                          .c_str());
  std::printf("  skeleton    %d joints%s%s\n", h.num_joints(), h.skeleton.joint_radius.empty() ? "" : ", explicit radii",
              h.clip_joint_offset.empty() ? "" : ", per-clip bone offsets");
  const engine::Skeleton skel = engine::build_skeleton(h.skeleton, engine::Params{});
  std::printf("  pairs       %zu sphere pairs, %zu capsule pairs (default parameters)\n", skel.sphere_pairs.size(),
              skel.capsule_pairs.size());
  for (int j = 0; j < h.num_joints(); ++j) {
    const int parent = h.skeleton.joint_parent[j];
    std::printf("    %3d %-24s parent %-24s radius %.4f m\n", j, h.skeleton.joint_name[j].c_str(),
                parent < 0 ? "-" : h.skeleton.joint_name[parent].c_str(), static_cast<double>(skel.joint_radius[j]));
  }
  print_provenance(path);
  const std::size_t shown = o.all ? h.clips.size() : std::min(h.clips.size(), kClipsShown);
  if (shown == h.clips.size()) std::printf("  clips:\n");
  else std::printf("  clips (first %zu of %zu; --all lists every one):\n", shown, h.clips.size());
  for (std::size_t k = 0; k < shown; ++k) {
    const engine::ClipInfo& c = h.clips[k];
    std::printf("    %-40s start %-10lld frames %-8lld fps %.6g\n", c.name.c_str(), static_cast<long long>(c.start),
                static_cast<long long>(c.length), static_cast<double>(c.fps));
  }
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Show what a motion dataset holds (validating its layout), and for a "
                                             "check or repair output its provenance and headline statistics");
  cmd->add_option("input", o->path, "Motion dataset (declash.motion HDF5)")->required();
  cmd->add_flag("--all", o->all, "List every clip (default: the first 20)");
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  cmd->callback([o] {
    apply_verbosity(o->quiet, o->log_level);
    print_info(*o);
  });
}

}  // namespace declash::cli
