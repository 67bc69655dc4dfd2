#pragma once
// The .npz arrays of an imported clip back from the HDF5 file: /source/npz/<clip> as stored, with the
// body pose values of every joint whose quaternion in the file differs from what import made of the
// source (the joints a repair changed) replaced by the file's rotation as axis-angle, in the source's
// dtype and byte order, on the source's hemisphere. Unchanged joints keep their source bits.

#include <memory>
#include <string>
#include <vector>

#include "engine/pipeline/motion.hpp"
#include "io/npz_writer.hpp"

namespace declash::io {

class SmplExporter {
 public:
  // Opens `path` (a declash.motion file) read-only for its /source/npz objects.
  explicit SmplExporter(const std::string& path);
  ~SmplExporter();
  SmplExporter(const SmplExporter&) = delete;
  SmplExporter& operator=(const SmplExporter&) = delete;

  bool has_clip(const std::string& clip) const;
  // `frames` holds the clip's frames (all of them, (w, x, y, z)) of a 24-joint file. *changed counts
  // the joint rotations rewritten. Throws Error(bad_data) naming the dataset when the stored arrays do
  // not fit the clip.
  std::vector<NpzEntry> clip_arrays(const std::string& clip, const engine::FrameBlock& frames, std::int64_t* changed) const;

 private:
  std::string path_;
  std::int64_t file_ = -1;
};

}  // namespace declash::io
