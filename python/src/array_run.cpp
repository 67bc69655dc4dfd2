#include "array_run.hpp"

#include <oneapi/tbb/global_control.h>

#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "cli/report.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "array_check.hpp"
#include "array_view.hpp"
#include "errors.hpp"
#include "gil_progress.hpp"

namespace py = pybind11;

namespace declash::python {
namespace {

ArrayView view_of(const py::array& a, const char* what) {
  const py::dtype type = a.dtype();
  if (type.kind() != 'f' || (type.itemsize() != 4 && type.itemsize() != 8))
    throw_usage_error(std::string(what) + " must be float32 or float64 (got " + py::str(py::handle(type)).cast<std::string>() + ")");
  ArrayView v;
  v.data = static_cast<const char*>(a.data());
  v.is_double = type.itemsize() == 8;
  for (py::ssize_t d = 0; d < a.ndim(); ++d) v.strides.push_back(a.strides(d));
  return v;
}

class ArraySource final : public engine::FrameSource {
 public:
  ArraySource(engine::MotionHeader header, ArrayView rotations, const ArrayView* root, bool xyzw)
      : header_(std::move(header)), rotations_(std::move(rotations)), xyzw_(xyzw) {
    if (root != nullptr) root_ = *root;
  }
  const engine::MotionHeader& header() const override { return header_; }
  std::int64_t chunk_frames() const override { return 1024; }
  void read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) override {
    start_read(begin, count, out);
    finish_read(out);
  }
  // The serial stage only sizes the block; the conversion runs on the workers (it reads the caller's
  // array, which nothing writes during the call), so the read stage never bounds the detection rate.
  void start_read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) override {
    out.begin = begin;
    out.resize(count, header_.num_joints());
  }
  void finish_read(engine::FrameBlock& out) const override {
    const int joints = header_.num_joints();
    const std::int64_t begin = out.begin;
    convert_frames(rotations_, xyzw_, joints, begin, out.count, out.local_rotation.data());
    for (std::int64_t f = 0; f < out.count; ++f)
      for (int c = 0; c < 3; ++c)
        out.root_translation[static_cast<std::size_t>(f * 3 + c)] =
            root_.data != nullptr ? static_cast<float>(root_.at(begin + f, c)) : 0.0f;
  }

 private:
  engine::MotionHeader header_;
  ArrayView rotations_;
  ArrayView root_;
  bool xyzw_;
};

// Per-frame statistics into preallocated arrays; repaired quaternions into `rotations_out` (C order, the
// input's dtype and order). A float64 quaternion whose float32 rounding the run left as it was is
// copied from the input's own value (so clean frames come back bit-identical), as the HDF5 writer does.
struct ArrayOutputs {
  std::uint8_t* status;
  float* energy_before;
  float* penetration_before;
  float* energy_after;
  float* penetration_after;
  std::int32_t* steps;
  float* rotation_change;
  char* rotations_out;  // null for check
};

class ArraySink final : public engine::FrameSink {
 public:
  ArraySink(ArrayOutputs out, const ArrayView& input, int joints, bool xyzw)
      : out_(out), input_(input), joints_(joints), xyzw_(xyzw) {}
  void write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) override {
    for (std::int64_t f = 0; f < block.count; ++f) {
      const engine::FrameStats& s = stats[static_cast<std::size_t>(f)];
      const std::int64_t i = block.begin + f;
      out_.status[i] = static_cast<std::uint8_t>(s.status);
      out_.energy_before[i] = s.before.total;
      out_.penetration_before[i] = s.before.penetration;
      out_.energy_after[i] = s.after.total;
      out_.penetration_after[i] = s.after.penetration;
      out_.steps[i] = s.steps;
      out_.rotation_change[i] = s.rotation_change;
    }
    if (out_.rotations_out == nullptr) return;
    const std::size_t item = input_.is_double ? 8 : 4;
    for (std::int64_t f = 0; f < block.count; ++f) {
      const std::int64_t i = block.begin + f;
      for (int j = 0; j < joints_; ++j) {
        const float* q = &block.local_rotation[static_cast<std::size_t>((f * joints_ + j) * 4)];
        char* dst = out_.rotations_out + static_cast<std::size_t>((i * joints_ + j) * 4) * item;
        bool unchanged = true;
        for (int c = 0; c < 4; ++c) {
          const float narrowed = input_.at_float(i, j, source_component(xyzw_, c));
          unchanged = unchanged && std::memcmp(&narrowed, &q[c], sizeof(float)) == 0;
        }
        for (int c = 0; c < 4; ++c) {
          const int at = source_component(xyzw_, c);
          if (!input_.is_double) {
            std::memcpy(dst + at * 4, &q[c], 4);
          } else {
            const double value = unchanged ? input_.at(i, j, at) : static_cast<double>(q[c]);
            std::memcpy(dst + at * 8, &value, 8);
          }
        }
      }
    }
  }
  void finish(const engine::RunSummary&) override {}

 private:
  ArrayOutputs out_;
  ArrayView input_;
  int joints_;
  bool xyzw_;
};

std::vector<engine::ClipInfo> clips_from(const py::object& clips, std::int64_t frames, double fps) {
  std::vector<engine::ClipInfo> out;
  if (clips.is_none()) {
    out.push_back({"clip_0", 0, frames, static_cast<float>(fps)});
    return out;
  }
  std::int64_t start = 0;
  for (const py::handle item : clips) {
    engine::ClipInfo clip;
    if (py::isinstance<py::tuple>(item) || py::isinstance<py::list>(item)) {
      const py::sequence pair = py::reinterpret_borrow<py::sequence>(item);
      if (pair.size() != 2) throw_usage_error("clips: each entry is a frame count or a (name, frame count) pair");
      clip.name = py::str(pair[0]).cast<std::string>();
      clip.length = pair[1].cast<std::int64_t>();
    } else {
      clip.name = "clip_" + std::to_string(out.size());
      clip.length = item.cast<std::int64_t>();
    }
    if (clip.length <= 0)
      throw_usage_error("clips[" + std::to_string(out.size()) + "]: a clip needs at least one frame (got " +
                        std::to_string(clip.length) + ")");
    clip.start = start;
    clip.fps = static_cast<float>(fps);
    start += clip.length;
    out.push_back(clip);
  }
  if (start != frames)
    throw_usage_error("clips: the frame counts add up to " + std::to_string(start) + ", but rotations has " +
                      std::to_string(frames) + " frames");
  return out;
}

template <class T>
py::array_t<T> vector_array(std::int64_t n) {
  return py::array_t<T>(static_cast<py::ssize_t>(n));
}

// The file pipeline over the arrays (repair, and check when asked for it).
engine::RunSummary run_pipeline_on_arrays(ArraySource& source, ArraySink& sink, const cli::ResolvedModel& model,
                                          const cli::RunOptions& options, bool repair) {
  engine::PipelineOptions pipeline;
  pipeline.repair = repair;
  pipeline.threads = options.threads;
  pipeline.batch_frames = options.batch_frames;
  pipeline.shard_frames = options.shard_frames;
  pipeline.shapes = model.custom ? &model.skeleton : nullptr;
  pipeline.pair_rules = model.rules;
  pipeline.progress = gil_progress(py::none());
  engine::RunSummary summary;
  {
    py::gil_scoped_release release;
    // the workers are joined before returning, so a later fork (the HDF5 preflight) finds none
    tbb::task_scheduler_handle workers{tbb::attach{}};
    summary = engine::run_pipeline(source, sink, options.params, pipeline);
    (void)tbb::finalize(workers, std::nothrow);
  }
  return summary;
}

py::dict result_dict(const engine::RunSummary& summary, bool repair, const py::array& status, const py::array& energy_before,
                     const py::array& penetration_before, const py::array& rotations_out, const py::array& energy_after,
                     const py::array& penetration_after, const py::array& steps, const py::array& rotation_change) {
  py::dict result;
  result["status"] = status;
  result["energy_before"] = energy_before;
  result["penetration_before"] = penetration_before;
  if (repair) {
    result["rotations"] = rotations_out;
    result["energy_after"] = energy_after;
    result["penetration_after"] = penetration_after;
    result["steps"] = steps;
    result["rotation_change"] = rotation_change;
  }
  py::list pairs;
  for (const engine::PairSummary& p : summary.pairs) {
    py::dict pair;
    pair["name"] = p.name;
    pair["kind"] = p.capsule ? "capsule" : "sphere";
    pair["a"] = p.a;
    pair["b"] = p.b;
    pair["frames_before"] = p.frames_before;
    if (repair) pair["frames_after"] = p.frames_after;
    pairs.append(pair);
  }
  result["pairs"] = pairs;
  const cli::ReportContext context{repair ? "repair" : "check", "<arrays>", ""};
  result["summary_json"] = cli::format_json_summary(summary, context);
  return result;
}

}  // namespace

py::dict run_on_arrays(const engine::SkeletonSpec& skeleton, const py::array& rotations, const py::object& root_translation,
                       const py::object& clips, const std::string& quat_order, double fps, RunKind kind,
                       const py::kwargs& params, ArrayPath path) {
  PythonRunOptions python_options = run_options_from_kwargs(params, kind);
  cli::RunOptions& options = python_options.run;
  if (quat_order != "xyzw" && quat_order != "wxyz")
    throw_usage_error("quat_order must be \"xyzw\" or \"wxyz\" (got \"" + quat_order + "\")");
  if (!(fps > 0.0)) throw_usage_error("fps must be > 0");
  const int joints = static_cast<int>(skeleton.joint_parent.size());
  if (rotations.ndim() != 3 || rotations.shape(1) != joints || rotations.shape(2) != 4) {
    std::string shape;
    for (py::ssize_t d = 0; d < rotations.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(rotations.shape(d));
    throw_usage_error("rotations must have shape [frames, " + std::to_string(joints) + ", 4] for this skeleton (got [" +
                      shape + "])");
  }
  const std::int64_t frames = rotations.shape(0);
  if (frames == 0) throw_usage_error("rotations holds no frames");
  const ArrayView input = view_of(rotations, "rotations");
  ArrayView root;
  py::array root_array;
  if (!root_translation.is_none()) {
    root_array = py::array::ensure(root_translation);
    if (!root_array || root_array.ndim() != 2 || root_array.shape(0) != frames || root_array.shape(1) != 3)
      throw_usage_error("root_translation must have shape [" + std::to_string(frames) + ", 3]");
    root = view_of(root_array, "root_translation");
  }

  engine::MotionHeader header;
  header.skeleton = skeleton;
  header.num_frames = frames;
  header.clips = clips_from(clips, frames, fps);

  const bool repair = kind == RunKind::repair;
  auto status = vector_array<std::uint8_t>(frames);
  auto energy_before = vector_array<float>(frames);
  auto penetration_before = vector_array<float>(frames);
  // the direct check writes only the three arrays it returns; the pipeline's sink writes all of them
  const bool direct = !repair && path == ArrayPath::direct;
  const std::int64_t sink_frames = direct ? 0 : frames;
  auto energy_after = vector_array<float>(sink_frames);
  auto penetration_after = vector_array<float>(sink_frames);
  auto steps = vector_array<std::int32_t>(sink_frames);
  auto rotation_change = vector_array<float>(sink_frames);
  py::array rotations_out;
  if (repair) rotations_out = py::array(rotations.dtype(), {static_cast<py::ssize_t>(frames), static_cast<py::ssize_t>(joints), py::ssize_t{4}});
  const ArrayOutputs outputs{status.mutable_data(), energy_before.mutable_data(), penetration_before.mutable_data(),
                             energy_after.mutable_data(), penetration_after.mutable_data(), steps.mutable_data(),
                             rotation_change.mutable_data(),
                             repair ? static_cast<char*>(rotations_out.mutable_data()) : nullptr};

  const bool xyzw = quat_order == "xyzw";
  ArraySource source(std::move(header), input, root_translation.is_none() ? nullptr : &root, xyzw);
  ArraySink sink(outputs, input, joints, xyzw);
  // the collision model as the CLI resolves it for a file: shapes, and pair rules with the same defaults
  const bool seed_method = repair && options.params.method == engine::Method::seed;
  cli::ResolvedModel model = cli::resolve_model(python_options.model, skeleton, options.params, !seed_method);
  cli::add_rigid_pairs(source, model, options.params, options.threads);
  engine::RunSummary summary;
  if (direct) {
    const CheckOutputs outputs_of_check{status.mutable_data(), energy_before.mutable_data(), penetration_before.mutable_data()};
    summary = check_arrays(source.header(), model.custom ? model.skeleton : skeleton, model.rules, options.params, input,
                           root_translation.is_none() ? nullptr : &root, xyzw, options.threads, options.batch_frames,
                           outputs_of_check);
  } else {
    summary = run_pipeline_on_arrays(source, sink, model, options, repair);
  }
  return result_dict(summary, repair, status, energy_before, penetration_before, rotations_out, energy_after,
                     penetration_after, steps, rotation_change);
}

}  // namespace declash::python
