// declash pairs: the pair table of a file's skeleton under the chosen shapes and pair rules: every pair,
// its kind, whether it is tested or why not, and how often it collides in the file (counted with every
// non-adjacent pair tested, so an excluded pair shows what excluding it hides). With --model FILE (a URDF or
// MJCF robot description) and no input: the robot's bodies, collision shapes and pairs, without motion.

#include <oneapi/tbb/global_control.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <new>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/model_options.hpp"
#include "cli/output_paths.hpp"
#include "cli/report.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "io/atomic_file.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/robot/robot_reader.hpp"
#include "io/srdf.hpp"

namespace declash::cli {
namespace {

struct PairsOptions {
  RunOptions run;
  ModelOptions model;
  std::string input;
  std::string json;
  std::string srdf;
  std::string robot;  // --model: a robot description
  bool all = false;  // also list adjacent pairs
  bool force = false;
};

struct Row {
  std::string a, b;
  bool capsule = false;
  engine::PairReason reason = engine::PairReason::active;
  std::string why;
  bool included = false;
  std::int64_t frames = -1;  // frames colliding with every non-adjacent pair tested; -1: not counted
};

class NullSink final : public engine::FrameSink {
 public:
  void write(const engine::FrameBlock&, std::span<const engine::FrameStats>) override {}
  void finish(const engine::RunSummary&) override {}
};

std::string json_text(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof(esc), "\\u%04x", c);
      out += esc;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// MoveIt's reason words where one fits (its setup assistant writes Adjacent, Default, Never, User)
std::string srdf_reason(const Row& r) {
  switch (r.reason) {
    case engine::PairReason::adjacent: return "Adjacent";
    case engine::PairReason::rest_overlap: return "Default";
    case engine::PairReason::degenerate: return "Degenerate";
    case engine::PairReason::no_shape: return "NoShape";
    case engine::PairReason::rigid: return "Rigid";
    default: break;
  }
  if (r.why.rfind("srdf: ", 0) == 0) return r.why.substr(6);
  return "User";
}

std::string status_text(const Row& r) {
  if (r.included) return "active (included: " + r.why + ")";
  if (r.reason == engine::PairReason::active) return "active";
  std::string s = std::string("excluded: ") + engine::pair_reason_name(r.reason);
  if (!r.why.empty()) s += " (" + r.why + ")";
  return s;
}

// --model without motion: the description's bodies, its geoms as shapes, its notes and its pairs
void run_robot(PairsOptions& o) {
  const io::RobotModel robot = io::read_robot(o.robot);
  const engine::SkeletonSpec& spec = robot.skeleton;
  const engine::Skeleton skel = engine::build_skeleton(spec, o.run.params);
  std::ostringstream out;
  const std::size_t bodies = robot.coordinate_joint.size() + 1;
  out << "declash pairs: " << o.robot << " (" << (robot.format == io::RobotFormat::urdf ? "URDF" : "MJCF") << " \""
      << robot.name << "\": " << spec.joint_name.size() << " skeleton joints, " << robot.coordinate_joint.size()
      << " moving joints)\n";
  for (const std::string& note : robot.notes) out << "  note: " << note << "\n";
  out << "  moving joints (motion file order):";
  for (std::size_t c = 0; c < robot.coordinate_joint.size(); ++c) {
    const engine::JointDof& d = spec.joint_dof[robot.coordinate_skeleton_joint[c]];
    char range[96] = "";
    if (engine::ball_has_cone(d))
      std::snprintf(range, sizeof(range), " up to %.4g rad", double(d.upper));
    else if (d.limited())
      std::snprintf(range, sizeof(range), " [%.4g, %.4g] %s", double(d.lower), double(d.upper),
                    d.type == engine::DofType::slide ? "m" : "rad");
    out << (c % 3 == 0 ? "\n    " : "  ") << robot.coordinate_joint[c] << " (" << engine::dof_type_name(d.type) << range << ")";
  }
  out << "\n";
  char line[512];
  if (!spec.bone_name.empty()) {
    std::snprintf(line, sizeof(line), "  %-36s %-28s %10s %10s\n", "shape", "moved by", "radius m", "length m");
    out << line;
    for (std::size_t j = bodies; j < spec.joint_name.size(); ++j) {
      if (spec.bone_name[j].empty()) continue;
      int body = spec.joint_parent[j];
      while (body >= static_cast<int>(bodies)) body = spec.joint_parent[body];
      std::snprintf(line, sizeof(line), "  %-36s %-28s %10.4f %10.4f\n", spec.bone_name[j].c_str(),
                    spec.joint_name[body].c_str(), double(skel.bone_radius[j]), double(skel.bone_length[j]));
      out << line;
    }
  }
  // a geom's capsule by the geom's name
  auto capsule = [&](int bone) {
    return bone < static_cast<int>(spec.bone_name.size()) && !spec.bone_name[bone].empty() ? spec.bone_name[bone]
                                                                                          : engine::capsule_name(skel, bone);
  };
  std::vector<std::string> tested;
  for (const engine::JointPair p : skel.sphere_pairs) tested.push_back(engine::sphere_name(skel, p.i) + " ~ " + engine::sphere_name(skel, p.j));
  for (const engine::BonePair p : skel.capsule_pairs) tested.push_back(capsule(p.m) + " ~ " + capsule(p.n));
  out << "  " << tested.size() << " pairs tested" << (spec.listed_pairs.empty() ? " (tree adjacency rule)" : " (the description's pair rule)") << ":\n";
  for (const std::string& t : tested) out << "    " << t << "\n";
  if (!o.json.empty()) {
    std::ostringstream j;
    j << "{\n  \"model\": " << json_text(o.robot) << ",\n  \"pairs\": [\n";
    for (std::size_t k = 0; k < tested.size(); ++k) j << "    " << json_text(tested[k]) << (k + 1 < tested.size() ? "," : "") << "\n";
    j << "  ]\n}\n";
    write_json_output(o.json, j.str());
  }
  if (!o.run.quiet) std::fputs(out.str().c_str(), is_standard_output(o.json) ? stderr : stdout);
}

void run(PairsOptions& o) {
  apply_run_options(o.run);
  if (!o.robot.empty() && o.input.empty()) {
    OutputPaths paths(o.force);
    paths.add_input(o.robot, "--model");
    paths.add_json_output(o.json);
    paths.check();
    run_robot(o);
    return;
  }
  if (o.input.empty()) throw CLI::ValidationError("input", "give a motion dataset, or --model FILE for a robot description's pairs");
  if (!o.robot.empty()) throw CLI::ValidationError("--model", "shows a robot description's pairs without motion: give no input file with it");
  OutputPaths paths(o.force);
  paths.add_input(o.input, "the input file (the positional argument)");
  paths.add_output(o.srdf, "--srdf");
  paths.add_json_output(o.json);
  paths.check();
  io::preflight_hdf5_input(o.input, io::PreflightScope::reader);
  io::Hdf5Reader reader(o.input);
  const engine::MotionHeader& header = reader.header();

  ResolvedModel model = resolve_model(o.model, header.skeleton, o.run.params, true);
  add_rigid_pairs(reader, model, o.run.params, o.run.threads);
  const engine::Skeleton skel = engine::build_skeleton(model.skeleton, o.run.params, model.rules);

  // how often each non-adjacent pair collides: one check with only the adjacency rule (and no-shape pairs out)
  engine::Params counting = o.run.params;
  counting.exclude_rest_overlaps = false;
  engine::PipelineOptions pipeline;
  pipeline.threads = o.run.threads;
  pipeline.batch_frames = o.run.batch_frames;
  pipeline.shard_frames = o.run.shard_frames;
  pipeline.shapes = &model.skeleton;
  NullSink sink;
  const engine::RunSummary summary = [&] {
    tbb::task_scheduler_handle workers{tbb::attach{}};
    engine::RunSummary s = engine::run_pipeline(reader, sink, counting, pipeline);
    (void)tbb::finalize(workers, std::nothrow);
    return s;
  }();
  std::map<std::string, std::int64_t> frames_of;
  for (const engine::PairSummary& p : summary.pairs) frames_of[p.name] = p.frames_before;
  const std::int64_t total_frames = summary.total.frames;

  std::vector<Row> rows;
  auto name_of = [&](const Row& r) { return r.a + " ~ " + r.b; };
  auto push = [&](bool capsule, int a, int b, engine::PairReason reason, std::string why, bool included) {
    Row r;
    r.capsule = capsule;
    r.a = capsule ? engine::capsule_name(skel, a) : engine::sphere_name(skel, a);
    r.b = capsule ? engine::capsule_name(skel, b) : engine::sphere_name(skel, b);
    r.reason = reason;
    r.why = std::move(why);
    r.included = included;
    if (const auto it = frames_of.find(name_of(r)); it != frames_of.end()) r.frames = it->second;
    rows.push_back(std::move(r));
  };
  std::map<std::pair<int, int>, const engine::ExcludedPair*> included_sphere, included_capsule;
  for (const engine::ExcludedPair& e : skel.included_pairs)
    (e.capsule ? included_capsule : included_sphere)[{e.a, e.b}] = &e;
  for (const engine::JointPair p : skel.sphere_pairs) {
    const auto it = included_sphere.find({p.i, p.j});
    push(false, p.i, p.j, it == included_sphere.end() ? engine::PairReason::active : it->second->reason,
         it == included_sphere.end() ? std::string() : it->second->why, it != included_sphere.end());
  }
  for (const engine::BonePair p : skel.capsule_pairs) {
    const auto it = included_capsule.find({p.m, p.n});
    push(true, p.m, p.n, it == included_capsule.end() ? engine::PairReason::active : it->second->reason,
         it == included_capsule.end() ? std::string() : it->second->why, it != included_capsule.end());
  }
  for (const engine::ExcludedPair& e : skel.excluded_pairs) push(e.capsule, e.a, e.b, e.reason, e.why, false);

  // the table: tested pairs by collision frequency, then the excluded ones by reason
  std::map<std::string, int> counts;
  for (const Row& r : rows) ++counts[r.included || r.reason == engine::PairReason::active ? "active" : engine::pair_reason_name(r.reason)];
  std::ostringstream table;
  table << "declash pairs: " << o.input << " (" << header.num_joints() << " joints, " << total_frames
        << " frames, shapes " << o.model.shapes << ")\n  ";
  bool first = true;
  for (const auto& [what, n] : counts) {
    table << (first ? "" : ", ") << what << " " << n;
    first = false;
  }
  table << "\n";
  char line[512];
  std::snprintf(line, sizeof(line), "  %-48s %-8s %-44s %s\n", "pair", "kind", "status", "frames colliding");
  table << line;
  for (const Row& r : rows) {
    if (r.reason == engine::PairReason::adjacent && !o.all) continue;
    std::string freq = "-";
    if (r.frames >= 0 && total_frames > 0)
      freq = std::to_string(r.frames) + " (" + [&] {
        char pct[32];
        std::snprintf(pct, sizeof(pct), "%.1f %%", 100.0 * double(r.frames) / double(total_frames));
        return std::string(pct);
      }() + ")";
    std::snprintf(line, sizeof(line), "  %-48s %-8s %-44s %s\n", name_of(r).c_str(), r.capsule ? "capsule" : "sphere",
                  status_text(r).c_str(), freq.c_str());
    table << line;
  }
  if (!o.all) table << "  (" << counts["adjacent"] << " adjacent pairs not listed; --all lists them)\n";

  if (!o.json.empty()) {
    std::ostringstream j;
    j << "{\n  \"file\": " << json_text(o.input) << ",\n  \"frames\": " << total_frames << ",\n  \"shapes\": "
      << json_text(o.model.shapes) << ",\n  \"pairs\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      j << "    {\"a\": " << json_text(r.a) << ", \"b\": " << json_text(r.b) << ", \"kind\": \""
        << (r.capsule ? "capsule" : "sphere") << "\", \"active\": "
        << (r.included || r.reason == engine::PairReason::active ? "true" : "false") << ", \"reason\": \""
        << engine::pair_reason_name(r.reason) << "\", \"why\": " << json_text(r.why) << ", \"frames_colliding\": ";
      if (r.frames >= 0) j << r.frames;
      else j << "null";
      j << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    j << "  ]\n}\n";
    write_json_output(o.json, j.str());
  }
  if (!o.srdf.empty()) {
    std::vector<io::SrdfPair> disabled;
    for (const Row& r : rows)
      if (!r.included && r.reason != engine::PairReason::active) disabled.push_back({r.a, r.b, srdf_reason(r)});
    io::write_file_atomically(o.srdf, io::format_srdf(header.skeleton.joint_name[0], disabled));
  }
  if (!o.run.quiet) std::fputs(table.str().c_str(), is_standard_output(o.json) ? stderr : stdout);
}

}  // namespace

void add_pairs_command(CLI::App& app) {
  auto o = std::make_shared<PairsOptions>();
  CLI::App* cmd = app.add_subcommand("pairs", "Print the pair table: every shape pair, tested or why not, and how often it collides");
  cmd->add_option("input", o->input, "Motion dataset (declash.motion HDF5)");
  cmd->add_option("--model", o->robot, "A robot description (URDF or MJCF): list its shapes and pairs, without motion");
  cmd->add_option("--json", o->json, "Also write the table as JSON here (-: to standard output)");
  cmd->add_option("--srdf", o->srdf, "Write the excluded pairs as an SRDF (<disable_collisions>), for --pairs");
  cmd->add_flag("--all", o->all, "Also list the adjacent pairs");
  add_force_flag(*cmd, o->force);
  add_model_options(*cmd, o->run.params, o->run.checks);
  add_shape_options(*cmd, o->model, o->run.checks);
  add_logging_options(*cmd, o->run);
  cmd->callback([o] { run(*o); });
}

}  // namespace declash::cli
