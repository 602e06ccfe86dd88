#include "stack_partition.hpp"

#include <functional>

namespace pinhole::acquisition::detail {
namespace {

struct Run {
  int first = 0;
  int length = 0;
};

Run longest_run(int size_z, const std::function<bool(int)>& ok) {
  Run best, current;
  for (int z = 0; z < size_z; ++z) {
    if (!ok(z)) {
      current.length = 0;
      continue;
    }
    if (current.length == 0) current.first = z;
    ++current.length;
    if (current.length > best.length) best = current;
  }
  return best;
}

}  // namespace

StackPartition partition_planes(int size_z, int size_c, const std::vector<bool>& present) {
  const auto has = [&](int z, int c) { return static_cast<bool>(present[static_cast<std::size_t>(z * size_c + c)]); };
  StackPartition p;
  p.set_aside.resize(static_cast<std::size_t>(size_c));

  Run run = longest_run(size_z, [&](int z) {
    for (int c = 0; c < size_c; ++c)
      if (!has(z, c)) return false;
    return true;
  });
  if (run.length > 0) {
    for (int c = 0; c < size_c; ++c) p.channels.push_back(c);
  } else {
    int best_c = -1;
    for (int c = 0; c < size_c; ++c) {
      const Run r = longest_run(size_z, [&](int z) { return has(z, c); });
      if (r.length > run.length) {
        run = r;
        best_c = c;
      }
    }
    if (best_c >= 0) p.channels.push_back(best_c);
  }
  p.first_z = run.first;
  p.size_z = run.length;

  std::vector<bool> in_main(present.size(), false);
  for (int z = run.first; z < run.first + run.length; ++z)
    for (int c : p.channels) {
      p.in_stack.push_back({z, c});
      in_main[static_cast<std::size_t>(z * size_c + c)] = true;
    }
  for (int c = 0; c < size_c; ++c)
    for (int z = 0; z < size_z; ++z) {
      if (!has(z, c)) p.missing.push_back({z, c});
      else if (!in_main[static_cast<std::size_t>(z * size_c + c)]) p.set_aside[static_cast<std::size_t>(c)].push_back({z, c});
    }
  p.complete = p.missing.empty();
  return p;
}

}  // namespace pinhole::acquisition::detail
