#include "cli/merge_parts.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "cli/output_paths.hpp"
#include "engine/pipeline/clip_segments.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "engine/pipeline/part_range.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "io/error.hpp"
#include "io/hdf5_parts.hpp"
#include "io/hdf5_reader.hpp"
#include "io/quat_order.hpp"
#include "io/hdf5_writer.hpp"

namespace declash::cli {
namespace {

using io::PartInfo;

// the single run's default shard length (cli/common_options.hpp), on which merge replays the writes
constexpr std::int64_t kShardFrames = 8192;

// provenance attributes that differ between the parts of one run by design
const std::set<std::string> kPerPartAttributes = {"part_index", "part_clips", "part_frames", "input_checksum", "created"};
// text attributes a run adds after the parameters (cli/model_options.cpp), in the order it adds them
const std::vector<std::string> kModelAttributes = {"shapes", "shapes_file", "shape_scale", "pair_rules"};

[[noreturn]] void refuse(const std::string& message) { throw io::Error(io::ErrorKind::bad_data, message); }

std::string label(const PartInfo& p) { return "part " + std::to_string(p.index + 1) + "/" + std::to_string(p.count); }

std::uint64_t parse_hex(const PartInfo& p, const std::string& text) {
  std::uint64_t value = 0;
  const auto [at, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (text.size() != 16 || ec != std::errc() || at != text.data() + text.size())
    refuse(p.path + ":/provenance attribute part_skeleton_hash: expected 16 hex digits, got \"" + text + "\"");
  return value;
}

// every fault of the set, before anything is written; returns the parts sorted by index
std::vector<PartInfo> check_parts(std::vector<PartInfo> parts) {
  const PartInfo& first = parts.front();
  for (const PartInfo& p : parts) {
    if (p.count != first.count)
      refuse("parts of different splits: " + first.path + " is " + label(first) + ", " + p.path + " is " + label(p));
    if (p.fingerprint != first.fingerprint || p.input_frames != first.input_frames || p.input_clips != first.input_clips ||
        p.skeleton_hash != first.skeleton_hash)
      refuse("parts of different inputs: " + first.path + " (" + std::to_string(first.input_frames) + " frames, " +
             std::to_string(first.input_clips) + " clips, fingerprint " + first.fingerprint + ") and " + p.path + " (" +
             std::to_string(p.input_frames) + " frames, " + std::to_string(p.input_clips) + " clips, fingerprint " +
             p.fingerprint + ")");
    if (p.has_frames != first.has_frames)
      refuse("parts of different commands: " + first.path + (first.has_frames ? " holds frames (repair)" : " holds statistics only (check)") +
             ", " + p.path + (p.has_frames ? " holds frames (repair)" : " holds statistics only (check)"));
    // the same binary, command and parameters: every recorded attribute but the per-part ones
    for (const auto* a : {&first, &p})
      for (const io::ProvenanceAttribute& attribute : a->provenance.attributes) {
        if (kPerPartAttributes.count(attribute.name) != 0) continue;
        const PartInfo& other = a == &first ? p : first;
        const io::ProvenanceAttribute* b = other.provenance.find(attribute.name);
        if (b == nullptr)
          refuse("parts made differently: " + a->path + " records " + attribute.name + " = " + attribute.text + ", " +
                 other.path + " does not");
        if (b->text != attribute.text)
          refuse("parts made with different parameters: " + first.path + " has " + attribute.name + " = " +
                 first.provenance.find(attribute.name)->text + ", " + p.path + " has " + p.provenance.find(attribute.name)->text);
      }
  }
  std::sort(parts.begin(), parts.end(), [](const PartInfo& a, const PartInfo& b) { return a.index < b.index; });
  for (std::size_t i = 1; i < parts.size(); ++i)
    if (parts[i].index == parts[i - 1].index)
      refuse("duplicated part: " + parts[i - 1].path + " and " + parts[i].path + " are both " + label(parts[i]));
  std::vector<std::string> missing;
  std::size_t at = 0;
  for (int k = 0; k < first.count; ++k) {
    if (at < parts.size() && parts[at].index == k) ++at;
    else missing.push_back(std::to_string(k + 1));
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 20; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 20) list += ", ... (" + std::to_string(missing.size()) + " in all)";
    std::string given;
    for (const PartInfo& p : parts) given += " " + p.path;
    refuse("incomplete set of parts of " + std::to_string(first.count) + ": part" + (missing.size() > 1 ? "s " : " ") +
           list + " missing (given:" + given + ")");
  }
  // contiguous and disjoint: each part starts where the one before ends
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const PartInfo& p = parts[i];
    const std::int64_t frame_begin = i == 0 ? 0 : parts[i - 1].frame_end;
    const std::int64_t clip_begin = i == 0 ? 0 : parts[i - 1].clip_end;
    if (p.frame_begin != frame_begin || p.clip_begin != clip_begin)
      refuse("parts that " + std::string(p.frame_begin < frame_begin ? "overlap" : "leave a gap") + ": " +
             (i == 0 ? std::string("the first part") : parts[i - 1].path + " ends at frame " + std::to_string(frame_begin)) +
             ", " + p.path + " (" + label(p) + ") begins at frame " + std::to_string(p.frame_begin));
  }
  const PartInfo& last = parts.back();
  if (last.frame_end != last.input_frames || last.clip_end != last.input_clips)
    refuse(last.path + " (" + label(last) + ") ends at frame " + std::to_string(last.frame_end) + ", clip " +
           std::to_string(last.clip_end) + "; the input has " + std::to_string(last.input_frames) + " frames, " +
           std::to_string(last.input_clips) + " clips");
  return parts;
}

}  // namespace

MergeResult merge_parts(const MergeRequest& request) {
  OutputPaths paths(request.force);
  for (const std::string& part : request.parts) paths.add_input(part, "a part file");
  paths.add_output(request.output, "-o");
  paths.add_json_output(request.json);
  paths.check();
  if (request.parts.empty()) refuse("no part files given");

  std::vector<PartInfo> infos;
  for (const std::string& path : request.parts) {
    if (!std::filesystem::exists(path)) throw io::Error(io::ErrorKind::missing_input, path + ": no such file");
    infos.push_back(io::read_part_info(path));
  }
  const std::vector<PartInfo> parts = check_parts(std::move(infos));
  const PartInfo& first = parts.front();
  const io::Provenance& provenance = first.provenance;

  // the skeleton and clip table, validated as an input's; each part's frames and statistics
  std::vector<std::unique_ptr<io::PartStatsReader>> stats;
  for (const PartInfo& p : parts) stats.push_back(std::make_unique<io::PartStatsReader>(p));
  const engine::MotionHeader header = io::read_header_without_frames(first.path, first.input_frames);
  if (header.num_frames != first.input_frames || static_cast<std::int64_t>(header.clips.size()) != first.input_clips)
    refuse(first.path + ": holds " + std::to_string(header.num_frames) + " frames and " + std::to_string(header.clips.size()) +
           " clips, but its provenance says the input had " + std::to_string(first.input_frames) + " and " +
           std::to_string(first.input_clips));
  // the split the parts claim is the one this binary computes from the clip table
  for (const PartInfo& p : parts) {
    const engine::PartRange r = engine::part_range(header, p.index, p.count);
    if (r.frame_begin != p.frame_begin || r.frame_end != p.frame_end)
      refuse(p.path + ": " + label(p) + " covers frames [" + std::to_string(p.frame_begin) + ", " +
             std::to_string(p.frame_end) + "), but that part of the input is [" + std::to_string(r.frame_begin) + ", " +
             std::to_string(r.frame_end) + ")");
  }

  MergeResult result;
  result.command = provenance.command();
  result.input_file = provenance.find("input_file") ? provenance.find("input_file")->text : std::string();
  engine::RunSummary& summary = result.summary;
  summary.repaired = provenance.is_repair();
  io::apply_provenance_params(provenance, summary.params);
  summary.clips.resize(header.clips.size());

  // pairs: names from the first part (the same in all), counts summed
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const io::PairStatsColumns pairs = stats[i]->read_pairs();
    if (i == 0) {
      for (std::size_t k = 0; k < pairs.name.size(); ++k) {
        engine::PairSummary s;
        s.name = pairs.name[k];
        s.capsule = pairs.capsule[k] != 0;
        s.a = pairs.a[k];
        s.b = pairs.b[k];
        summary.pairs.push_back(std::move(s));
      }
      summary.rest_excluded_pairs = pairs.rest_excluded;
    }
    if (pairs.name.size() != summary.pairs.size())
      refuse(parts[i].path + ":/stats/pairs: " + std::to_string(pairs.name.size()) + " pairs, but " + first.path + " has " +
             std::to_string(summary.pairs.size()));
    for (std::size_t k = 0; k < pairs.name.size(); ++k) {
      if (pairs.name[k] != summary.pairs[k].name)
        refuse(parts[i].path + ":/stats/pairs/name: pair " + std::to_string(k) + " is " + pairs.name[k] + ", in " +
               first.path + " " + summary.pairs[k].name);
      summary.pairs[k].frames_before += pairs.frames_before[k];
      summary.pairs[k].frames_after += pairs.frames_after[k];
    }
    summary.broadphase.tested += static_cast<std::uint64_t>(pairs.broadphase_tested);
    summary.broadphase.culled += static_cast<std::uint64_t>(pairs.broadphase_culled);
  }

  // the writer, as the single run made it
  io::WriteOptions options;
  options.mode = first.has_frames ? io::WriteMode::repaired : io::WriteMode::stats_only;
  options.command = result.command;
  options.input_name = result.input_file;
  for (const std::string& name : kModelAttributes)
    if (const io::ProvenanceAttribute* a = provenance.find(name)) options.provenance_text.emplace_back(name, a->text);
  // a run with its own shapes replaced the input's radii after copying /skeleton: so does the merge
  const io::ProvenanceAttribute* replaced = provenance.find("part_shapes_replaced");
  if (replaced != nullptr && replaced->text == "1") options.shapes = &header.skeleton;
  const io::FrameLayout layout = io::stats_layout(first.path);
  auto writer = std::make_unique<io::Hdf5Writer>(request.output, first.path, header, layout, first.quat_order, options);

  const auto start = std::chrono::steady_clock::now();
  const std::int64_t chunk = std::max<std::int64_t>(1, layout.chunk_frames);
  const std::int64_t shard = (kShardFrames + chunk - 1) / chunk * chunk;
  const int joints = header.num_joints();
  // a robot's joint coordinates (/frames/joint_position) travel with its frames
  const int coordinates = first.has_frames && !header.skeleton.joint_dof.empty() ? header.num_coordinates() : 0;
  engine::InputChecksum checksum;
  checksum.set_skeleton_hash(parse_hex(first, first.skeleton_hash));
  const engine::ClipSegments segments(header);
  engine::FrameBlock block, piece;
  std::vector<engine::FrameStats> frame_stats;
  std::vector<std::uint64_t> hashes;
  std::size_t p = 0;  // the part holding the next frame
  if (request.progress) request.progress(0, header.num_frames);
  // a float64 input's unchanged values are reread from the part that holds them: one write per part then
  const bool per_part_writes = first.has_frames && writer->rereads_unchanged_frames();
  const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
  for (std::int64_t begin = 0; begin < header.num_frames; begin += shard) {
    const std::int64_t count = std::min(shard, header.num_frames - begin);
    frame_stats.resize(static_cast<std::size_t>(count));
    hashes.resize(static_cast<std::size_t>(count));
    block.resize(first.has_frames ? count : 0, joints, coordinates);
    block.begin = begin;
    block.count = count;
    for (std::int64_t at = begin; at < begin + count;) {
      while (parts[p].frame_end <= at) ++p;
      const std::int64_t n = std::min(begin + count, parts[p].frame_end) - at;
      const auto offset = static_cast<std::size_t>(at - begin);
      stats[p]->read_frame_stats(at, n, frame_stats.data() + offset);
      stats[p]->read_input_hashes(at, n, hashes.data() + offset);
      if (first.has_frames) {
        stats[p]->read_frames(at, n, joints, piece, coordinates);
        if (per_part_writes) {
          writer->reread_unchanged_frames_from(parts[p].path);
          writer->write(piece, std::span<const engine::FrameStats>(frame_stats.data() + offset, static_cast<std::size_t>(n)));
        } else {
          std::copy(piece.local_rotation.begin(), piece.local_rotation.end(),
                    block.local_rotation.begin() + static_cast<std::ptrdiff_t>(offset * per_frame));
          std::copy(piece.root_translation.begin(), piece.root_translation.end(),
                    block.root_translation.begin() + static_cast<std::ptrdiff_t>(offset * 3));
          std::copy(piece.joint_position.begin(), piece.joint_position.end(),
                    block.joint_position.begin() + static_cast<std::ptrdiff_t>(offset * static_cast<std::size_t>(coordinates)));
        }
      }
      at += n;
    }
    if (!per_part_writes) writer->write(block, frame_stats);
    for (const std::uint64_t h : hashes) checksum.add_frame_hash(h);
    segments.for_each(begin, count, [&](std::int64_t f0, std::int64_t len, int clip) {
      for (std::int64_t f = f0; f < f0 + len; ++f) {
        const engine::FrameStats& s = frame_stats[static_cast<std::size_t>(f - begin)];
        if (clip >= 0) engine::accumulate_frame(summary.clips[static_cast<std::size_t>(clip)], s);
        engine::accumulate_frame(summary.total, s);
      }
    });
    if (request.progress) request.progress(begin + count, header.num_frames);
  }
  summary.input_checksum = checksum.value();
  writer->finish(summary);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.threads = 1;
  spdlog::info("merge: {} parts of {} -> {} ({} frames, {} clips)", parts.size(), result.input_file, request.output,
               header.num_frames, header.clips.size());
  return result;
}

}  // namespace declash::cli
