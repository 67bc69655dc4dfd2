#pragma once
// MoveIt's SRDF as a pair table: <disable_collisions link1="A" link2="B" reason="Adjacent"/> lines,
// read so that an existing SRDF is honoured, and written so that a user can edit what declash decided.
// Link names are the pair table's shape names (a joint for a sphere, "Parent-Child" for a capsule).

#include <string>
#include <vector>

namespace declash::io {

struct SrdfPair {
  std::string link1;
  std::string link2;
  std::string reason;
};

// Every <disable_collisions> of the <robot> in the file; throws io::Error naming the file and the
// element's index (missing_input when unreadable, bad_data for bad XML or a missing link1/link2).
std::vector<SrdfPair> read_srdf(const std::string& path);

// An SRDF document with one <disable_collisions> per pair, under <robot name="robot_name">.
std::string format_srdf(const std::string& robot_name, const std::vector<SrdfPair>& pairs);

}  // namespace declash::io
