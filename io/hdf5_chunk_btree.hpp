#pragma once
// Every chunk record of a chunked HDF5 dataset in one walk of its chunk index, read with pread. libhdf5
// 1.10's H5Dget_chunk_info_by_coord (and H5Dget_chunk_info) iterate the index from its first chunk on
// every call, so asking it for every chunk costs O(chunks^2) (0.8 s per dataset at 9,766 chunks); this
// walk is O(chunks). It reads only the layout libhdf5 writes by default (the earliest file format, as
// declash's writer and h5py's default do): a version-1 object header whose version-3 layout message
// points at a version-1 B-tree of chunks, 8-byte addresses and lengths. Anything else, or anything that
// does not parse, is a false return: the caller asks libhdf5 per chunk, as before. The caller checks the
// records against libhdf5 (io/direct_rotations.cpp); this file only parses, with every read bounded by
// the file's size and every count by max_chunks, so a hostile file cannot make it loop or overrun.

#include <hdf5.h>

#include <cstdint>
#include <vector>

namespace declash::io {

struct IndexedChunk {
  std::uint64_t first_row = 0;  // the chunk's logical offset along dimension 0 (the others must be 0)
  std::uint64_t address = 0;    // file offset of its stored bytes
  std::uint32_t bytes = 0;      // stored size
  std::uint32_t mask = 0;       // filter mask: bit i set = filter i skipped
};

// The records of `dataset` (open in the file whose descriptor is fd, file_size bytes), in the index's
// order (ascending logical offset), into out; chunk is the dataset's chunk shape. False (out then
// unspecified) when the format is not the one above, a structure is out of bounds or inconsistent, a
// chunk's offset along a dimension other than 0 is not 0, or there are more than max_chunks records.
bool walk_chunk_btree(int fd, std::uint64_t file_size, hid_t dataset, const std::vector<hsize_t>& chunk,
                      std::size_t max_chunks, std::vector<IndexedChunk>& out);

}  // namespace declash::io
