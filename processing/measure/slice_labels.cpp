#include "measure/slice_labels.hpp"

#include <algorithm>
#include <bit>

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

// First x >= from whose bit equals value, or end.
int next_bit(const std::uint64_t* words, int from, int end, bool value) {
  int w = from >> 6;
  std::uint64_t word = (value ? words[w] : ~words[w]) & (~std::uint64_t(0) << (from & 63));
  while (!word) {
    if ((++w << 6) >= end) return end;
    word = value ? words[w] : ~words[w];
  }
  return std::min(end, (w << 6) + std::countr_zero(word));
}

// Scratch reused across calls (union-find parents, label of each root), so
// labelling allocates nothing once warm.
thread_local std::vector<std::int32_t> t_parent, t_root_label;

}  // namespace

int SliceLabels::run_at(int x, int y) const {
  const auto first = runs.begin() + row_begin[y], last = runs.begin() + row_begin[y + 1];
  const auto it = std::upper_bound(first, last, x, [](int v, const Run& r) { return v < r.begin; });
  return int(it - runs.begin()) - 1;
}

void label_slice(const SliceMask& mask, const SliceSamples& values, double iso, AmbiguityMode mode,
                 SliceLabels& out) {
  const int pw = mask.padded_width(), ph = mask.padded_height(), words = mask.words_per_row();
  out.padded_width = pw;
  out.padded_height = ph;
  out.row_begin.clear();
  out.runs.clear();
  out.is_in.clear();
  out.voxels.clear();
  out.edge.clear();
  out.count = 0;

  // Runs, row by row: alternate out / in starting out (the ring). The rows
  // outside rows_in() are one out-run each, made at once.
  const SliceMask::Span band = mask.rows_in();
  const int y0 = band.empty() ? ph : band.first, y1 = band.empty() ? ph : band.end;
  out.runs.assign(std::size_t(y0), SliceLabels::Run{0, 0});
  out.row_begin.resize(std::size_t(y0));
  for (int y = 0; y < y0; ++y) out.row_begin[std::size_t(y)] = y;
  for (int y = y0; y < y1; ++y) {
    out.row_begin.push_back(std::int32_t(out.runs.size()));
    const std::uint64_t* bits = mask.row(y);
    const SliceMask::Span span = mask.span(y);
    out.runs.push_back({0, 0});
    if (span.empty()) continue;  // all out: the one run
    int x = next_bit(bits, span.first << 6, pw, true);
    bool in = true;
    while (x < pw) {
      out.runs.push_back({x, 0});
      x = next_bit(bits, x, pw, !in);
      in = !in;
    }
  }
  for (int y = y1; y < ph; ++y) {
    out.row_begin.push_back(std::int32_t(out.runs.size()));
    out.runs.push_back({0, 0});
  }
  out.row_begin.push_back(std::int32_t(out.runs.size()));

  // Every row's first run holds the ring's column 0, so all of them are the
  // outer background, row 0's run: joined from the start, which lets the
  // loops below pass over the rows that are nothing else (most of them).
  auto& parent = t_parent;
  parent.resize(out.runs.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = std::int32_t(i);
  for (int y = 1; y < ph; ++y) parent[std::size_t(out.row_begin[y])] = 0;
  // Row pairs with an in-pixel: (y - 1, y) for y in [y0, y1].
  for (int y = std::max(y0, 1); y <= std::min(y1, ph - 1); ++y) {
    if (out.background_row(y - 1) && out.background_row(y)) continue;  // no in-pixel, no 2x2 block
    // 4-neighbours across rows: overlapping runs of one class (runs alternate
    // from out, so a run's class is the parity of its index within the row).
    const int a0 = out.row_begin[y - 1], a1 = out.row_begin[y];
    const int b0 = a1, b1 = out.row_begin[y + 1];
    for (int i = a0, j = b0; i < a1 && j < b1;) {
      if (((i - a0) & 1) == ((j - b0) & 1)) unite(parent, i, j);
      const int ei = out.run_end(i, y - 1), ej = out.run_end(j, y);
      if (ei <= ej) ++i;
      if (ej <= ei) ++j;
    }
    // Diagonals: the 2x2 blocks a (x-1, y-1), b (x, y-1), c (x, y), d (x-1, y)
    // with a == c != b == d, found 64 at a time.
    const std::uint64_t* up = mask.row(y - 1);
    const std::uint64_t* lo = mask.row(y);
    // Both rows are 0 outside their spans: only the words of the spans, and
    // the word after them (its bit 0 pairs with their bit 63), hold blocks.
    const SliceMask::Span rows = mask.span(y - 1).cover(mask.span(y));
    if (rows.empty()) continue;
    for (int w = rows.first; w < std::min(words, rows.end + 1); ++w) {
      const std::uint64_t u = up[w], l = lo[w];
      const std::uint64_t u1 = (u << 1) | (w ? up[w - 1] >> 63 : 0);  // bit x = up[x - 1]
      const std::uint64_t l1 = (l << 1) | (w ? lo[w - 1] >> 63 : 0);
      for (std::uint64_t m = ~(u1 ^ l) & ~(u ^ l1) & (u1 ^ u); m; m &= m - 1) {
        const int x = (w << 6) + std::countr_zero(m);
        const bool a_in = mask.in(x - 1, y - 1);
        // p, q: the in-corners; r, s: the out-corners.
        const int px = a_in ? x - 1 : x, py = y - 1, qx = a_in ? x : x - 1, qy = y;
        const int rx = a_in ? x : x - 1, ry = y - 1, sx = a_in ? x - 1 : x, sy = y;
        const bool join = join_in_corners(values.at(px, py), values.at(qx, qy), values.at(rx, ry),
                                          values.at(sx, sy), iso, mode);
        if (join) {
          unite(parent, out.run_at(px, py), out.run_at(qx, qy));
        } else {
          unite(parent, out.run_at(rx, ry), out.run_at(sx, sy));
        }
      }
    }
  }

  auto& root_label = t_root_label;
  root_label.assign(out.runs.size(), -1);
  // Label 0: the outer background, first in raster order (row 0 is the ring).
  root_label[0] = out.count++;
  out.is_in.push_back(0);
  out.voxels.push_back(0);
  out.edge.push_back(1);
  for (int y = y0; y < y1; ++y) {
    if (out.background_row(y)) continue;  // label 0, as made
    for (int i = out.row_begin[y]; i < out.row_begin[y + 1]; ++i) {
      const int r = find(parent, i);
      const bool in = (i - out.row_begin[y]) & 1;
      if (root_label[r] < 0) {
        root_label[r] = out.count++;
        out.is_in.push_back(in);
        out.voxels.push_back(0);
        out.edge.push_back(0);
      }
      const int l = root_label[r];
      out.runs[i].label = l;
      const int begin = out.runs[i].begin, end = out.run_end(i, y);
      if (in) {
        out.voxels[l] += std::uint64_t(end - begin);
        // In-pixels next to the ring: the object touches the stack's border.
        if (y == 1 || y == ph - 2 || begin == 1 || end == pw - 1) out.edge[l] = 1;
      } else if (y == 0 || y == ph - 1 || begin == 0 || end == pw) {
        out.edge[l] = 1;
      }
    }
  }
}

}  // namespace pinhole::processing::mc
