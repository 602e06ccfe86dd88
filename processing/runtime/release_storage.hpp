#pragma once

#include <vector>

namespace pinhole::processing::runtime {

// Frees a vector's memory. `v = {}` would not: it picks the initializer-list
// assignment, which empties the vector but keeps its capacity.
template <class T>
void release_storage(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

}  // namespace pinhole::processing::runtime
