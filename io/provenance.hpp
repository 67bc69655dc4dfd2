#pragma once
// The /provenance attributes of a declash file (DESIGN §2): which command made it, from which input
// (file name and checksum), with which parameters. compare judges a repair with the collision model it
// records; info shows it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/params.hpp"

namespace declash::io {

struct ProvenanceAttribute {
  std::string name;
  std::string text;               // strings as they are; numbers as the shortest decimal of their stored type
  std::optional<double> number;   // numeric attributes
};

struct Provenance {
  std::vector<ProvenanceAttribute> attributes;  // by name, in HDF5's name order; empty: no /provenance
  const ProvenanceAttribute* find(const std::string& name) const;
  // "repair" (or "check", "import bvh", "generate"); empty when not recorded
  std::string command() const;
  // true when this file is the output of a repair (attribute repaired = 1)
  bool is_repair() const;
  // the input checksum recorded by check or repair, as written (16 hex digits); empty when absent
  std::string input_checksum() const;
};

// Reads /provenance of the file at path (an empty Provenance when the group is absent). The file must be
// readable HDF5 (open it with Hdf5Reader first for a validated error).
Provenance read_provenance(const std::string& path);

// Totals of a check's or repair's /stats/clips: each integer column summed over the clips (frames,
// colliding_before, colliding_after, clean, repaired, reduced, unchanged, invalid, smoothed), in file order.
struct StatsTotals {
  std::vector<std::pair<std::string, std::int64_t>> counts;  // empty: the file has no /stats/clips
  std::int64_t count(const std::string& name) const;
};
StatsTotals read_stats_totals(const std::string& path);

// Sets every Params field the provenance records (rho, lambda, exclude_depth, ..., method) into params,
// and returns the names of the fields it set.
std::vector<std::string> apply_provenance_params(const Provenance& provenance, engine::Params& params);

}  // namespace declash::io
