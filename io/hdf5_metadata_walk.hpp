#pragma once
// What a run parses of an input after Hdf5Reader has opened it, read up front by the preflight child
// (io/hdf5_preflight.hpp) so that a libhdf5 fault there happens in the child: the whole chunk index of
// both frame datasets (H5Dget_num_chunks walks every index node) and their first and last frame; with
// copies, also every attribute of every object and the contents of every dataset a derived file copies
// (everything but the two frame datasets and the regenerated /stats, /masks and /provenance).
// libhdf5's clean failures in the walk are ignored: the run reports those itself, with its own message;
// only what libhdf5 does to the process matters here.

#include "io/hdf5_reader.hpp"

namespace declash::io {

// Throws io::Error only where the run would (a first or last frame the reader refuses).
void walk_input_metadata(Hdf5Reader& reader, bool include_copied_objects);

}  // namespace declash::io
