#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "dividing/line_run.hpp"

namespace pinhole::processing::dividing {

enum class CubeKind : std::uint8_t {
  Outside,   // every corner < iso: no inside cell
  Inside,    // every corner >= iso: every cell inside
  Straddle,  // divided: its cells are runs
};

// A voxel cube's side towards a neighbour that comes later in y or z: its n x n
// cells there, as n runs along x with their owners (a slab's node, or once the
// slab is done, an object). Uniform sides need no runs.
struct CubeSide {
  CubeKind kind = CubeKind::Outside;
  int owner = -1;  // Inside: the node or object of every cell
  int face = -1;   // Straddle: its runs in a FacePool
};

// The runs of straddling cubes' sides, n per side.
class FacePool {
 public:
  explicit FacePool(int n = 1) : n_(n) {}
  int add() {
    runs_.resize(runs_.size() + std::size_t(n_));
    owners_.resize(owners_.size() + std::size_t(n_));
    return int(runs_.size() / std::size_t(n_)) - 1;
  }
  LineRun* runs(int face) { return runs_.data() + std::size_t(face) * n_; }
  const LineRun* runs(int face) const { return runs_.data() + std::size_t(face) * n_; }
  int* owners(int face) { return owners_.data() + std::size_t(face) * n_; }
  const int* owners(int face) const { return owners_.data() + std::size_t(face) * n_; }
  std::vector<int>& all_owners() { return owners_; }
  void clear() {
    runs_.clear();
    owners_.clear();
  }
  void swap(FacePool& o) {
    std::swap(n_, o.n_);
    runs_.swap(o.runs_);
    owners_.swap(o.owners_);
  }

 private:
  int n_;
  std::vector<LineRun> runs_;
  std::vector<int> owners_;
};

// A slab's top sides, row by row, sparse: maximal spans of cubes with the same
// uniform side, and one entry per straddling cube; outside cubes are gaps.
struct SideSpan {
  int begin = 0, end = 0;  // cube x range
  CubeSide side;
};

// Compares the facing sides of two neighbouring cubes, cell row by cell row
// (n runs): cells of one that face outside cells of the other are exposed,
// overlapping inside cells join. exposed_a(owner, cells), exposed_b(owner,
// cells) and join(owner_a, owner_b) receive the outcome.
template <class ExposedA, class ExposedB, class Join>
void compare_sides(int n, const CubeSide& a, const LineRun* a_runs, const int* a_owners,
                   const CubeSide& b, const LineRun* b_runs, const int* b_owners,
                   ExposedA&& exposed_a, ExposedB&& exposed_b, Join&& join) {
  using K = CubeKind;
  if (a.kind == K::Outside && b.kind == K::Outside) return;
  if (a.kind != K::Straddle && b.kind != K::Straddle) {
    if (a.kind == K::Inside && b.kind == K::Inside) {
      join(a.owner, b.owner);
    } else if (a.kind == K::Inside) {
      exposed_a(a.owner, n * n);
    } else {
      exposed_b(b.owner, n * n);
    }
    return;
  }
  const LineRun full{0, std::uint8_t(n)};
  for (int s = 0; s < n; ++s) {
    const LineRun ra = a.kind == K::Straddle ? a_runs[s] : a.kind == K::Inside ? full : LineRun{};
    const LineRun rb = b.kind == K::Straddle ? b_runs[s] : b.kind == K::Inside ? full : LineRun{};
    const int common = overlap(ra, rb);
    const int oa = a.kind == K::Straddle ? a_owners[s] : a.owner;
    const int ob = b.kind == K::Straddle ? b_owners[s] : b.owner;
    if (ra.length() > common) exposed_a(oa, ra.length() - common);
    if (rb.length() > common) exposed_b(ob, rb.length() - common);
    if (common > 0) join(oa, ob);
  }
}

}  // namespace pinhole::processing::dividing
