#pragma once
// A saved stack's planes as `pinhole measure` measures them: read from the
// file and, with --local-operator, passed through that operator first (per
// plane, 2-D, as the report did), every time a plane is read, so that a plane
// read back for an auto iso is the same as the one pushed. With --unmix or
// --bleach-passes the planes are the corrected ones (corrected_planes.hpp).

#include <memory>
#include <optional>

#include "corrected_planes.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/local_operator.hpp"

namespace pinhole::cli {

class FilteredPlanes {
 public:
  // `corrected`: the channel's unmixed / bleach-normalised planes, read in place of the file's.
  FilteredPlanes(acquisition::StackReader& reader, int channel,
                 std::optional<processing::LocalOperator> op,
                 std::shared_ptr<const CorrectedPlanes> corrected = nullptr)
      : reader_(reader), channel_(channel), op_(op), corrected_(std::move(corrected)) {}

  drivers::Frame read(int z) const;
  const std::optional<processing::LocalOperator>& local_operator() const { return op_; }

 private:
  acquisition::StackReader& reader_;
  int channel_;
  std::optional<processing::LocalOperator> op_;
  std::shared_ptr<const CorrectedPlanes> corrected_;
};

}  // namespace pinhole::cli
