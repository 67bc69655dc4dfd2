#pragma once
// A repair of one HDF5 file into another through the library, as the CLI runs it but with the test's own
// parameters, threads and shard length (small shards: several shards even on small files).

#include <cstdint>
#include <string>

#include "engine/params.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/pipeline/run_summary.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"

namespace declash::io::testing {

inline engine::RunSummary repair_file(const std::string& input, const std::string& output, const engine::Params& params,
                                      int threads, std::int64_t shard_frames) {
  Hdf5Reader reader(input);
  WriteOptions options;
  options.mode = WriteMode::repaired;
  options.command = "repair";
  Hdf5Writer writer(output, reader, options);
  engine::PipelineOptions pipeline;
  pipeline.repair = true;
  pipeline.threads = threads;
  pipeline.shard_frames = shard_frames;
  return engine::run_pipeline(reader, writer, params, pipeline);
}

}  // namespace declash::io::testing
