#pragma once
// `pinhole measure --unmix FILE` and `--bleach-passes N`: the measured
// channel of a saved stack unmixed against its partner channel (the matrix
// names both) and/or bleach-normalised (N interleaved upward passes, as pinhole
// scans them), the way a chondron plan corrects its channels before measuring
// (acquisition/engine/channel_pair_correction.hpp). The whole channel is
// corrected once and kept in memory.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/channel_stack.hpp"

namespace pinhole::cli {

class CorrectedPlanes {
 public:
  // Nothing to correct: nullptr. BadInput for a bad matrix file, channels the
  // stack lacks, or a correction that cannot be made (the message says which).
  static std::shared_ptr<const CorrectedPlanes> make(acquisition::StackReader& reader, int channel,
                                                     const std::string& unmix_file,
                                                     int bleach_passes);

  drivers::Frame read(int z) const;
  // What was done, for the report's "corrections".
  const nlohmann::json& record() const { return record_; }

 private:
  processing::ChannelStack stack_;
  drivers::Frame template_;
  nlohmann::json record_;
};

}  // namespace pinhole::cli
