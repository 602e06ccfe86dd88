#include "measure/slice_labels.hpp"

#include <numeric>

#include "measure/face_decider.hpp"

namespace pinhole::processing::mc {
namespace {

int find(std::vector<std::int32_t>& parent, int n) {
  while (parent[n] != n) {
    parent[n] = parent[parent[n]];
    n = parent[n];
  }
  return n;
}

void unite(std::vector<std::int32_t>& parent, int a, int b) {
  a = find(parent, a);
  b = find(parent, b);
  if (a < b) {
    parent[b] = a;
  } else if (b < a) {
    parent[a] = b;
  }
}

}  // namespace

SliceLabels label_slice(const float* values, const std::uint8_t* in, int pw, int ph, double iso,
                        AmbiguityMode mode) {
  const std::size_t n = std::size_t(pw) * ph;
  std::vector<std::int32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      const int p = y * pw + x;
      if (x > 0 && in[p] == in[p - 1]) unite(parent, p, p - 1);
      if (y > 0 && in[p] == in[p - pw]) unite(parent, p, p - pw);
      if (x > 0 && y > 0) {
        // The 2x2 block with corners a (x-1,y-1), b (x,y-1), c (x,y), d (x-1,y).
        const int a = p - pw - 1, b = p - pw, c = p, d = p - 1;
        if (in[a] == in[c] && in[b] == in[d] && in[a] != in[b]) {
          const int pi = in[a] ? a : b, qi = in[a] ? c : d;
          const int ri = in[a] ? b : a, si = in[a] ? d : c;
          const bool join = join_in_corners(values[pi], values[qi], values[ri], values[si], iso, mode);
          if (join) {
            unite(parent, pi, qi);
          } else {
            unite(parent, ri, si);
          }
        }
      }
    }
  }
  SliceLabels out;
  out.label.assign(n, -1);
  std::vector<std::int32_t> root_label(n, -1);
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      const int p = y * pw + x;
      const int r = find(parent, p);
      if (root_label[r] < 0) {
        root_label[r] = out.count++;
        out.is_in.push_back(in[p]);
        out.voxels.push_back(0);
        out.edge.push_back(0);
      }
      const int l = root_label[r];
      out.label[p] = l;
      const bool ring = x == 0 || y == 0 || x == pw - 1 || y == ph - 1;
      const bool next_to_ring = x == 1 || y == 1 || x == pw - 2 || y == ph - 2;
      if (!ring) out.voxels[l] += in[p];
      if (ring || (in[p] && next_to_ring)) out.edge[l] = 1;
    }
  }
  return out;
}

}  // namespace pinhole::processing::mc
