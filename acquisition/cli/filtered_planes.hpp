#pragma once
// A saved stack's planes as `pinhole measure` measures them: read from the
// file and, with --local-operator, passed through that operator first (per
// plane, 2-D, as the report did), every time a plane is read, so that a plane
// read back for an auto iso is the same as the one pushed.

#include <optional>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/local_operator.hpp"

namespace pinhole::cli {

class FilteredPlanes {
 public:
  FilteredPlanes(acquisition::StackReader& reader, int channel,
                 std::optional<processing::LocalOperator> op)
      : reader_(reader), channel_(channel), op_(op) {}

  drivers::Frame read(int z) const;
  const std::optional<processing::LocalOperator>& local_operator() const { return op_; }

 private:
  acquisition::StackReader& reader_;
  int channel_;
  std::optional<processing::LocalOperator> op_;
};

}  // namespace pinhole::cli
