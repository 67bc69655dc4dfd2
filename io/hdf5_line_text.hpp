#pragma once
// Lines of text kept in a file as one deflated uint8 dataset, each line ended by '\n' (/source/bvh and
// /source/robot's frame_text): variable-length strings would live uncompressed in the heap, and the
// text of the values is most of a motion file.

#include <hdf5.h>

#include <string>
#include <string_view>
#include <vector>

namespace declash::io {

// Throws Error(write_failed) naming context. The chunks are deflated on `threads` worker threads (the
// same bytes as libhdf5's filter, which deflates them one after the other inside H5Dwrite).
void write_line_text(hid_t group, const char* name, const std::vector<std::string>& lines, hid_t dcpl,
                     const std::string& context, int threads = 1);
// The same from the lines already joined, each ended by '\n'.
void write_line_text(hid_t group, const char* name, std::string_view text, hid_t dcpl, const std::string& context,
                     int threads = 1);
// Throws Error(bad_data) naming context for a dataset that is not one-dimensional or lacks its last '\n'.
std::vector<std::string> read_line_text(hid_t group, const char* name, const std::string& context);
// The dataset's text as it is stored, its lines joined (checked as read_line_text).
std::string read_joined_line_text(hid_t group, const char* name, const std::string& context);

}  // namespace declash::io
