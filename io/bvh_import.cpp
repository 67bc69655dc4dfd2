#include "io/bvh_import.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <system_error>

#include "io/bvh_reader.hpp"
#include "io/error.hpp"
#include "io/ordered_parallel.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

bool has_bvh_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".bvh";
}

// every *.bvh below folder, sorted by path relative to it so the clip order never depends on the file system
std::vector<BvhSource> folder_sources(const fs::path& folder) {
  std::vector<std::pair<std::string, fs::path>> found;
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code type_ec;
    if (it->is_regular_file(type_ec) && has_bvh_extension(it->path()))
      found.emplace_back(it->path().lexically_relative(folder).generic_string(), it->path());
  }
  if (ec) throw Error(ErrorKind::missing_input, folder.string() + ": cannot list folder: " + ec.message());
  if (found.empty()) throw Error(ErrorKind::missing_input, folder.string() + ": no .bvh files in this folder");
  std::sort(found.begin(), found.end());
  std::vector<BvhSource> out;
  for (auto& [relative, file] : found) out.push_back({file, bvh_clip_name(relative)});
  return out;
}

// how clip's topology differs from the reference's, or empty when it does not
std::string topology_difference(const engine::SkeletonSpec& ref, const engine::SkeletonSpec& clip) {
  const std::size_t n = clip.joint_parent.size();
  if (n != ref.joint_parent.size())
    return std::to_string(n) + " joints, expected " + std::to_string(ref.joint_parent.size());
  for (std::size_t j = 0; j < n; ++j) {
    if (clip.joint_name[j] == ref.joint_name[j] && clip.joint_parent[j] == ref.joint_parent[j]) continue;
    auto describe = [](const engine::SkeletonSpec& s, std::size_t k) {
      const std::int32_t p = s.joint_parent[k];
      return "'" + s.joint_name[k] + "' (parent " + (p < 0 ? std::string("none") : "'" + s.joint_name[p] + "'") + ")";
    };
    return "joint " + std::to_string(j) + " is " + describe(clip, j) + ", expected " + describe(ref, j);
  }
  return {};
}

// one line per distinct warning, however many files share it
void summarise_warnings(const std::vector<BvhClip>& infos, const LengthUnit& unit, std::vector<std::string>& out) {
  const std::size_t total = infos.size();
  auto files_note = [total](std::size_t count, const std::string& first) {
    if (total == 1) return first + ": ";
    if (count == 1) return first + " (1 of " + std::to_string(total) + " files): ";
    return first + " and " + std::to_string(count - 1) + " more of " + std::to_string(total) + " files: ";
  };
  std::map<std::string, std::pair<std::size_t, std::string>> promotions;  // text -> (files, first file)
  std::vector<std::string> order;
  for (const BvhClip& c : infos) {
    const std::string text = promotion_warning(c);
    if (text.empty()) continue;
    auto [it, fresh] = promotions.try_emplace(text, 0, c.source);
    if (fresh) order.push_back(text);
    ++it->second.first;
  }
  for (const std::string& text : order) out.push_back(files_note(promotions[text].first, promotions[text].second) + text);

  std::size_t wrong = 0;
  const BvhClip* first = nullptr;
  double lo = 0.0, hi = 0.0;
  for (const BvhClip& c : infos) {
    if (height_warning(c, unit).empty()) continue;
    if (wrong++ == 0) {
      first = &c;
      lo = hi = c.height;
    }
    lo = std::min(lo, c.height);
    hi = std::max(hi, c.height);
  }
  if (first != nullptr) {
    std::string text = height_warning(*first, unit);
    if (wrong > 1) text += " (heights from " + std::to_string(lo) + " to " + std::to_string(hi) + " m)";
    out.push_back(files_note(wrong, first->source) + text);
  }
}

}  // namespace

std::string bvh_clip_name(const fs::path& relative) {
  std::string name = fs::path(relative).replace_extension().generic_string();
  std::replace(name.begin(), name.end(), '/', '_');
  std::replace(name.begin(), name.end(), '\\', '_');
  return name;
}

std::vector<BvhSource> collect_bvh_sources(const std::vector<fs::path>& inputs) {
  std::vector<BvhSource> out;
  for (const fs::path& input : inputs) {
    std::error_code ec;
    const fs::file_status status = fs::status(input, ec);
    if (ec || !fs::exists(status))
      throw Error(ErrorKind::missing_input, input.string() + ": no such file or folder");
    if (fs::is_directory(status)) {
      std::vector<BvhSource> inside = folder_sources(input);
      out.insert(out.end(), inside.begin(), inside.end());
    } else {
      out.push_back({input, bvh_clip_name(input.filename())});
    }
  }
  if (out.empty()) throw Error(ErrorKind::missing_input, "no BVH files to import");
  // clip names are how masks and statistics refer to clips: they must be unique
  std::map<std::string, const BvhSource*> seen;
  for (const BvhSource& s : out) {
    auto [it, fresh] = seen.emplace(s.clip_name, &s);
    if (!fresh)
      throw Error(ErrorKind::bad_data, "clip name '" + s.clip_name + "' would be given to both " +
                                           it->second->file.string() + " and " + s.file.string() +
                                           ": import them from a common folder so their names keep their paths");
  }
  return out;
}

namespace {

// Clips of one topology gathered into one dataset, in the order they are added.
class DatasetBuilder {
 public:
  explicit DatasetBuilder(const LengthUnit& unit) { layout_.unit = unit; }
  void add(BvhClip& clip, const std::string& clip_name) {
    layout_.add(std::move(clip.text), clip.source);
    engine::MotionHeader& header = data_.header;
    if (header.clips.empty()) header.skeleton = clip.skeleton;
    offsets_differ_ = offsets_differ_ || clip.skeleton.joint_offset != header.skeleton.joint_offset;
    offsets_.insert(offsets_.end(), clip.skeleton.joint_offset.begin(), clip.skeleton.joint_offset.end());
    header.clips.push_back({clip_name, header.num_frames, clip.num_frames, clip.fps});
    header.num_frames += clip.num_frames;
    auto& frames = data_.frames;
    frames.local_rotation.insert(frames.local_rotation.end(), clip.local_rotation.begin(), clip.local_rotation.end());
    frames.root_translation.insert(frames.root_translation.end(), clip.root_translation.begin(), clip.root_translation.end());
  }
  bool empty() const { return data_.header.clips.empty(); }
  // room for the frame lines up front (the files' sizes bound them), so the text is not copied as it grows
  void reserve_text(std::size_t bytes) { layout_.frame_text.reserve(bytes); }
  const engine::SkeletonSpec& skeleton() const { return data_.header.skeleton; }
  BvhSourceSet take_layout() { return std::move(layout_); }
  engine::MotionData finish() {
    if (offsets_differ_) data_.header.clip_joint_offset = std::move(offsets_);
    data_.frames.begin = 0;
    data_.frames.count = data_.header.num_frames;
    return std::move(data_);
  }

 private:
  engine::MotionData data_;
  BvhSourceSet layout_;
  std::vector<float> offsets_;  // [K][J][3], kept only if some clip differs from the first
  bool offsets_differ_ = false;
};

void note_height(const BvhClip& clip, BvhImportFacts* facts) {
  if (facts == nullptr) return;
  if (clip.height < facts->min_height) {
    facts->min_height = clip.height;
    facts->min_height_file = clip.source;
  }
  if (clip.height > facts->max_height) {
    facts->max_height = clip.height;
    facts->max_height_file = clip.source;
  }
}

// files are read and converted on the workers, a few per thread ahead of the dataset being built
std::size_t window(int threads) { return 4 * static_cast<std::size_t>(std::max(threads, 1)); }
auto read_source(const std::vector<BvhSource>& sources, const LengthUnit& unit) {
  return [&sources, &unit](std::size_t i) { return read_bvh(sources[i].file, unit, nullptr); };
}

// the clip without its frames, kept for the warnings
BvhClip facts_only(BvhClip&& clip) {
  clip.local_rotation = {};
  clip.root_translation = {};
  clip.text = {};
  return std::move(clip);
}

}  // namespace

engine::MotionData import_bvh(const std::vector<BvhSource>& sources, const LengthUnit& unit,
                              std::vector<std::string>* warnings, BvhImportFacts* facts, BvhSourceSet* layout,
                              int threads) {
  if (sources.empty()) throw Error(ErrorKind::missing_input, "no BVH files to import");
  DatasetBuilder builder(unit);
  std::vector<std::string> mismatches;   // files whose topology differs from the first
  std::vector<BvhClip> infos;            // per-clip facts for the warnings, without their frames
  const bool skip = facts != nullptr && facts->skip_mismatched;
  std::size_t bytes = 0;
  for (const BvhSource& source : sources) {
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(source.file, ec);
    if (!ec) bytes += static_cast<std::size_t>(size);
  }
  builder.reserve_text(bytes);

  ordered_parallel<BvhClip>(sources.size(), threads, window(threads), read_source(sources, unit),
                            [&](std::size_t i, BvhClip&& clip) {
    const BvhSource& source = sources[i];
    if (!builder.empty()) {
      if (const std::string diff = topology_difference(builder.skeleton(), clip.skeleton); !diff.empty()) {
        // keep reading, so the error lists every file that differs, not only the first
        mismatches.push_back(source.file.string() + " (" + diff + ")");
        return;
      }
    }
    if (mismatches.empty() || skip) {
      builder.add(clip, source.clip_name);
      note_height(clip, facts);
    }
    infos.push_back(facts_only(std::move(clip)));
  });

  if (!mismatches.empty() && skip) {
    facts->skipped = mismatches;
  } else if (!mismatches.empty()) {
    std::string list;
    constexpr std::size_t kListed = 20;
    for (std::size_t k = 0; k < std::min(kListed, mismatches.size()); ++k) list += "\n  " + mismatches[k];
    if (mismatches.size() > kListed) list += "\n  ... and " + std::to_string(mismatches.size() - kListed) + " more";
    throw Error(ErrorKind::bad_data, std::to_string(mismatches.size()) + " of " + std::to_string(sources.size()) +
                                         " BVH files differ in topology (joint names and parents) from " +
                                         sources.front().file.string() + " (" +
                                         std::to_string(builder.skeleton().joint_parent.size()) +
                                         " joints); one dataset holds one topology: import with -o FOLDER/ for "
                                         "one dataset per topology, or --skip-mismatched to leave them out:" + list);
  }
  if (warnings != nullptr) summarise_warnings(infos, unit, *warnings);
  if (layout != nullptr) *layout = builder.take_layout();
  return builder.finish();
}

std::string topology_name(const engine::SkeletonSpec& skeleton) {
  // FNV-1a over names and parents: the same topology always gets the same name
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  auto add = [&](const void* bytes, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) hash = (hash ^ static_cast<const unsigned char*>(bytes)[i]) * 0x100000001b3ULL;
  };
  for (std::size_t j = 0; j < skeleton.joint_name.size(); ++j) {
    add(skeleton.joint_name[j].data(), skeleton.joint_name[j].size() + 1);
    add(&skeleton.joint_parent[j], sizeof(std::int32_t));
  }
  std::string root = skeleton.joint_name.empty() ? "empty" : skeleton.joint_name[0];
  for (char& c : root)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "%08llx", static_cast<unsigned long long>(hash & 0xffffffffULL));
  return root + "-" + std::to_string(skeleton.joint_name.size()) + "joints-" + suffix;
}

std::vector<BvhTopologyDataset> import_bvh_by_topology(const std::vector<BvhSource>& sources, const LengthUnit& unit,
                                                       std::vector<std::string>* warnings, BvhImportFacts* facts,
                                                       int threads) {
  if (sources.empty()) throw Error(ErrorKind::missing_input, "no BVH files to import");
  std::vector<DatasetBuilder> builders;
  std::vector<BvhTopologyDataset> out;
  std::vector<BvhClip> infos;
  ordered_parallel<BvhClip>(sources.size(), threads, window(threads), read_source(sources, unit),
                            [&](std::size_t i, BvhClip&& clip) {
    const BvhSource& source = sources[i];
    std::size_t k = 0;
    while (k < builders.size() && !topology_difference(builders[k].skeleton(), clip.skeleton).empty()) ++k;
    if (k == builders.size()) {
      builders.emplace_back(unit);
      out.emplace_back().name = topology_name(clip.skeleton);
    }
    builders[k].add(clip, source.clip_name);
    out[k].files.push_back(source.file.string());
    note_height(clip, facts);
    infos.push_back(facts_only(std::move(clip)));
  });
  for (std::size_t k = 0; k < builders.size(); ++k) {
    out[k].layout = builders[k].take_layout();
    out[k].data = builders[k].finish();
  }
  if (warnings != nullptr) summarise_warnings(infos, unit, *warnings);
  return out;
}

engine::MotionData import_bvh_paths(const std::vector<fs::path>& inputs, const LengthUnit& unit,
                                    std::vector<std::string>* warnings, BvhImportFacts* facts, BvhSourceSet* layout,
                                    int threads) {
  return import_bvh(collect_bvh_sources(inputs), unit, warnings, facts, layout, threads);
}

}  // namespace declash::io
