#pragma once
// Lines of text kept in a file as one deflated uint8 dataset, each line ended by '\n' (/source/bvh and
// /source/robot's frame_text): variable-length strings would live uncompressed in the heap, and the
// text of the values is most of a motion file.

#include <hdf5.h>

#include <string>
#include <vector>

namespace declash::io {

// Throws Error(write_failed) naming context.
void write_line_text(hid_t group, const char* name, const std::vector<std::string>& lines, hid_t dcpl,
                     const std::string& context);
// Throws Error(bad_data) naming context for a dataset that is not one-dimensional or lacks its last '\n'.
std::vector<std::string> read_line_text(hid_t group, const char* name, const std::string& context);

}  // namespace declash::io
