// declash info: what a file holds, validated.

#include <cstdio>
#include <memory>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "engine/skeleton.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"

namespace declash::cli {
namespace {

void print_info(const std::string& path) {
  io::preflight_hdf5_input(path);
  io::Hdf5Reader reader(path);  // validates the whole layout
  const engine::MotionHeader& h = reader.header();
  const io::FrameLayout& layout = reader.layout();
  std::printf("%s: declash.motion v1, quat_order %s\n", path.c_str(), io::quat_order_name(reader.quat_order()));
  std::printf("  frames      %lld in %zu clips\n", static_cast<long long>(h.num_frames), h.clips.size());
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
  const std::size_t shown = std::min<std::size_t>(h.clips.size(), 20);
  std::printf("  clips (first %zu):\n", shown);
  for (std::size_t k = 0; k < shown; ++k) {
    const engine::ClipInfo& c = h.clips[k];
    std::printf("    %-40s start %-10lld frames %-8lld fps %.6g\n", c.name.c_str(), static_cast<long long>(c.start),
                static_cast<long long>(c.length), static_cast<double>(c.fps));
  }
}

}  // namespace

void add_info_command(CLI::App& app) {
  struct InfoOptions {
    std::string path;
    bool quiet = false;  // info's listing is its output; --quiet silences log lines only
    std::string log_level = "info";
  };
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Show what a motion dataset holds (validating its layout)");
  cmd->add_option("input", o->path, "Motion dataset (declash.motion HDF5)")->required();
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  cmd->callback([o] {
    apply_verbosity(o->quiet, o->log_level);
    print_info(o->path);
  });
}

}  // namespace declash::cli
