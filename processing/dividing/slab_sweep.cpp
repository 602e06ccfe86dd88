#include "dividing/slab_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace pinhole::processing::dividing {

namespace {

int first_sample_in(double iso) {
  if (!(iso > 0)) return 0;
  if (iso > 65535) return 65536;
  return int(std::ceil(iso));
}

}  // namespace

SlabSweep::SlabSweep(const SweepGrid& grid)
    : g_(grid),
      n_(1 << grid.levels),
      cols_(grid.width - 1),
      rows_(grid.height - 1),
      slabs_(grid.depth - 1),
      first_in_(first_sample_in(grid.iso)),
      runs_(std::size_t(n_) * n_),
      left_runs_(std::size_t(n_) * n_),
      line_node_(std::size_t(n_) * n_, -1),
      left_line_node_(std::size_t(n_) * n_, -1),
      side_runs_(std::size_t(n_)),
      side_owners_(std::size_t(n_)),
      back_(std::size_t(cols_)),
      row_(std::size_t(cols_)),
      back_pool_(n_),
      row_pool_(n_),
      below_(std::size_t(cols_)),
      column_in_(std::size_t(grid.width)),
      active_(std::size_t(grid.width)),
      prev_top_(n_),
      cur_top_(n_) {}

void SlabSweep::measure(int k, const std::uint16_t* lower, const std::uint16_t* upper,
                        double z_lower, double z_upper, SumsForest& objects) {
  objects_ = &objects;
  nodes_.clear();
  node_object_.clear();
  z0_ = z_lower;
  dz_ = z_upper - z_lower;
  const double n = n_;
  cell_volume_ = g_.pixel_x_um * g_.pixel_y_um * dz_ / (n * n * n);
  face_area_[0] = g_.pixel_y_um * dz_ / (n * n);
  face_area_[1] = g_.pixel_x_um * dz_ / (n * n);
  face_area_[2] = g_.pixel_x_um * g_.pixel_y_um / (n * n);
  cur_spans_.clear();
  cur_row_begin_.clear();
  cur_top_.clear();
  reset_sides(back_, back_touched_);  // row 0 has none behind it
  back_pool_.clear();
  const std::size_t w = std::size_t(g_.width);
  for (int j = 0; j < rows_; ++j) {
    cur_row_begin_.push_back(int(cur_spans_.size()));
    expand_below(k, j);
    row_pool_.clear();
    left_kind_ = CubeKind::Outside;
    const std::uint16_t* l0 = lower + j * w;
    const std::uint16_t* l1 = l0 + w;
    const std::uint16_t* u0 = upper + j * w;
    const std::uint16_t* u1 = u0 + w;
    mark_active(k, j, l0, l1, u0, u1);
    for (int i = 0; i < cols_; ++i) {
      if (left_kind_ == CubeKind::Outside) {
        // Skip what has nothing to measure, eight cubes at a time.
        std::uint64_t word = 0;
        while (i + 8 <= cols_ && (std::memcpy(&word, active_.data() + i, 8), word == 0)) i += 8;
        while (i < cols_ && !active_[std::size_t(i)]) ++i;
        if (i == cols_) break;
      }
      const CubeCorners c{l0[i], l0[i + 1], l1[i], l1[i + 1], u0[i], u0[i + 1], u1[i], u1[i + 1]};
      measure_cube(k, j, i, c);
    }
    clear_below(k, j);
    back_.swap(row_);
    back_touched_.swap(row_touched_);
    reset_sides(row_, row_touched_);
    back_pool_.swap(row_pool_);
  }
  cur_row_begin_.push_back(int(cur_spans_.size()));
  resolve();
  prev_spans_.swap(cur_spans_);
  prev_row_begin_.swap(cur_row_begin_);
  prev_top_.swap(cur_top_);
}

void SlabSweep::measure_cube(int k, int j, int i, const CubeCorners& c) {
  int in = 0;
  for (std::int32_t s : c) in += s >= first_in_;
  CubeSide cur;
  cur.kind = in == 8 ? CubeKind::Inside : in > 0 ? CubeKind::Straddle : CubeKind::Outside;
  if (cur.kind == CubeKind::Straddle) divide(i, j, c);
  if (cur.kind == CubeKind::Inside) {
    node_ = left_kind_ == CubeKind::Inside ? left_node_ : new_node();
    cur.owner = node_;
    add_uniform(i, j);
  }
  // Sides on the stack's border have no neighbour: borders() counts them.
  if (i > 0) x_side(cur);
  if (j > 0) y_side(i, cur);
  if (k > 0) z_side(i, cur);
  borders(k, j, i, cur);
  count_voxels(k, j, i, c, cur);
  record_sides(i, cur);
  left_kind_ = cur.kind;
  left_node_ = node_;
  if (cur.kind == CubeKind::Straddle) {
    left_runs_.swap(runs_);
    left_line_node_.swap(line_node_);
  }
}

void SlabSweep::divide(int i, int j, const CubeCorners& c) {
  divide_cube(c, g_.iso, g_.levels, runs_);
  pieces_.find(runs_, n_);
  const double n = n_;
  const double px = g_.pixel_x_um, py = g_.pixel_y_um;
  const int first_node = nodes_.size();
  for (const PieceStats& p : pieces_.pieces) {
    ObjectSums& s = nodes_.member(new_node());
    s.volume = double(p.cells) * cell_volume_;
    s.moment = {s.volume * px * (i + double(p.twice_centre[0]) / (2 * n * double(p.cells))),
                s.volume * py * (j + double(p.twice_centre[1]) / (2 * n * double(p.cells))),
                s.volume * (z0_ + dz_ * double(p.twice_centre[2]) / (2 * n * double(p.cells)))};
    s.extend({(i + p.lo[0] / n) * px, (j + p.lo[1] / n) * py, z0_ + p.lo[2] / n * dz_},
             {(i + p.hi[0] / n) * px, (j + p.hi[1] / n) * py, z0_ + p.hi[2] / n * dz_});
    for (int a = 0; a < 3; ++a) s.area += double(p.faces[a]) * face_area_[a];
  }
  for (std::size_t t = 0; t < runs_.size(); ++t) {
    line_node_[t] = runs_[t].empty() ? -1 : first_node + pieces_.line_piece[t];
  }
}

void SlabSweep::add_uniform(int i, int j) {
  ObjectSums& s = nodes_.member(node_);
  const double px = g_.pixel_x_um, py = g_.pixel_y_um;
  const double v = px * py * dz_;
  s.volume += v;
  s.moment[0] += v * (i + 0.5) * px;
  s.moment[1] += v * (j + 0.5) * py;
  s.moment[2] += v * (z0_ + 0.5 * dz_);
  s.extend({i * px, j * py, z0_}, {(i + 1) * px, (j + 1) * py, z0_ + dz_});
}

// The x = 0 side of the cube in hand against the x = n - 1 side of the one
// before it: one cell per line.
void SlabSweep::x_side(const CubeSide& cur) {
  using K = CubeKind;
  const K lk = left_kind_, ck = cur.kind;
  if (lk == K::Outside && ck == K::Outside) return;
  const std::int64_t all = std::int64_t(n_) * n_;
  if (lk != K::Straddle && ck != K::Straddle) {
    if (lk == K::Inside && ck == K::Outside) expose(left_node_, all, face_area_[0]);
    if (lk == K::Outside && ck == K::Inside) expose(node_, all, face_area_[0]);
    return;  // inside next to inside: one node already
  }
  for (std::size_t t = 0; t < std::size_t(all); ++t) {
    const bool a = lk == K::Inside || (lk == K::Straddle && left_runs_[t].end == n_);
    const bool b =
        ck == K::Inside || (ck == K::Straddle && runs_[t].begin == 0 && !runs_[t].empty());
    if (!a && !b) continue;
    const int oa = lk == K::Straddle ? left_line_node_[t] : left_node_;
    const int ob = ck == K::Straddle ? line_node_[t] : node_;
    if (a && b) {
      join_nodes(oa, ob);
    } else {
      expose(a ? oa : ob, 1, face_area_[0]);
    }
  }
}

// The y = 0 side against the previous row's y = n - 1 side (same slab).
void SlabSweep::y_side(int i, const CubeSide& cur) {
  if (back_[i].kind == CubeKind::Outside && cur.kind == CubeKind::Outside) return;
  if (cur.kind == CubeKind::Straddle) {
    for (int w = 0; w < n_; ++w) {
      side_runs_[w] = runs_[std::size_t(n_) * w];
      side_owners_[w] = line_node_[std::size_t(n_) * w];
    }
  }
  const CubeSide& a = back_[i];
  const LineRun* a_runs = a.kind == CubeKind::Straddle ? back_pool_.runs(a.face) : nullptr;
  const int* a_owners = a.kind == CubeKind::Straddle ? back_pool_.owners(a.face) : nullptr;
  const double area = face_area_[1];
  compare_sides(
      n_, a, a_runs, a_owners, cur, side_runs_.data(), side_owners_.data(),
      [&](int node, int cells) { expose(node, cells, area); },
      [&](int node, int cells) { expose(node, cells, area); },
      [&](int x, int y) { join_nodes(x, y); });
}

// The z = 0 side against the previous slab's z = n - 1 side, whose cells
// belong to objects already.
void SlabSweep::z_side(int i, const CubeSide& cur) {
  const CubeSide& a = below_[i];
  if (a.kind == CubeKind::Outside && cur.kind == CubeKind::Outside) return;
  const LineRun* a_runs = a.kind == CubeKind::Straddle ? prev_top_.runs(a.face) : nullptr;
  const int* a_owners = a.kind == CubeKind::Straddle ? prev_top_.owners(a.face) : nullptr;
  const double area = face_area_[2];
  compare_sides(
      n_, a, a_runs, a_owners, cur, runs_.data(), line_node_.data(),
      [&](int object, int cells) { objects_->member(object).area += cells * area; },
      [&](int node, int cells) { expose(node, cells, area); },
      [&](int object, int node) { link(node, object); });
}

// Faces on the samples' hull: exposed, and the object is cut there.
void SlabSweep::borders(int k, int j, int i, const CubeSide& cur) {
  if (cur.kind == CubeKind::Outside) return;
  const bool lo[3] = {i == 0, j == 0, k == 0};
  const bool hi[3] = {i == cols_ - 1, j == rows_ - 1, k == slabs_ - 1};
  const std::size_t n = std::size_t(n_);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      if (!(side ? hi[axis] : lo[axis])) continue;
      if (cur.kind == CubeKind::Inside) {
        expose(node_, std::int64_t(n) * n, face_area_[axis], true);
        continue;
      }
      if (axis == 0) {
        for (std::size_t t = 0; t < n * n; ++t) {
          const LineRun r = runs_[t];
          if (!r.empty() && (side ? r.end == n_ : r.begin == 0))
            expose(line_node_[t], 1, face_area_[0], true);
        }
        continue;
      }
      // The n lines of that side: v fixed (y) or w fixed (z).
      for (std::size_t s = 0; s < n; ++s) {
        const std::size_t fixed = side ? n - 1 : 0;
        const std::size_t t = axis == 1 ? fixed + n * s : s + n * fixed;
        if (!runs_[t].empty()) expose(line_node_[t], runs_[t].length(), face_area_[axis], true);
      }
    }
  }
}

// Each sample once: at corner 0 of its cube, or at the far corner of the
// stack's last cubes; counted when the smallest cube at that corner is in.
void SlabSweep::count_voxels(int k, int j, int i, const CubeCorners& c, const CubeSide& cur) {
  if (cur.kind == CubeKind::Outside) return;
  const bool last[3] = {i == cols_ - 1, j == rows_ - 1, k == slabs_ - 1};
  for (int b = 0; b < 8; ++b) {
    const int bx = b & 1, by = (b >> 1) & 1, bz = b >> 2;
    if ((bx && !last[0]) || (by && !last[1]) || (bz && !last[2])) continue;
    if (c[b] < first_in_) continue;
    if (cur.kind == CubeKind::Inside) {
      ++nodes_.member(node_).voxels;
      continue;
    }
    const std::size_t t = std::size_t(by ? n_ - 1 : 0) + std::size_t(n_) * (bz ? n_ - 1 : 0);
    if (runs_[t].holds(bx ? n_ - 1 : 0)) ++nodes_.member(line_node_[t]).voxels;
  }
}

void SlabSweep::record_sides(int i, const CubeSide& cur) {
  const std::size_t n = std::size_t(n_);
  if (cur.kind != CubeKind::Outside) row_touched_.push_back(i);
  if (cur.kind == CubeKind::Inside) {
    row_[i] = cur;
    if (!cur_spans_.empty() && int(cur_spans_.size()) > cur_row_begin_.back()) {
      SideSpan& last = cur_spans_.back();
      if (last.end == i && last.side.kind == CubeKind::Inside && last.side.owner == cur.owner) {
        last.end = i + 1;
        return;
      }
    }
    cur_spans_.push_back({i, i + 1, cur});
    return;
  }
  if (cur.kind != CubeKind::Straddle) return;
  CubeSide back = cur;
  back.face = row_pool_.add();
  for (std::size_t w = 0; w < n; ++w) {
    row_pool_.runs(back.face)[w] = runs_[n - 1 + n * w];
    row_pool_.owners(back.face)[w] = line_node_[n - 1 + n * w];
  }
  row_[i] = back;
  CubeSide top = cur;
  top.face = cur_top_.add();
  std::copy_n(runs_.begin() + std::ptrdiff_t(n * (n - 1)), n, cur_top_.runs(top.face));
  std::copy_n(line_node_.begin() + std::ptrdiff_t(n * (n - 1)), n, cur_top_.owners(top.face));
  cur_spans_.push_back({i, i + 1, top});
}

void SlabSweep::expand_below(int k, int j) {
  if (k == 0) return;
  for (int s = prev_row_begin_[j]; s < prev_row_begin_[j + 1]; ++s) {
    const SideSpan& span = prev_spans_[s];
    std::fill(below_.begin() + span.begin, below_.begin() + span.end, span.side);
  }
}

// A cube has something to measure when a sample of its four rows is >= iso,
// or the cube behind it (y) or below it (z) has inside cells; or when the
// cube before it in the row (x) has, which the caller sees as it goes.
void SlabSweep::mark_active(int k, int j, const std::uint16_t* l0, const std::uint16_t* l1,
                            const std::uint16_t* u0, const std::uint16_t* u1) {
  const std::size_t w = std::size_t(g_.width);
  const std::uint16_t t = std::uint16_t(std::min(first_in_, 65535));
  const std::uint8_t can = first_in_ <= 65535;
  // Plain pointers, so that the byte stores are not taken to alias the rows (the loops vectorise).
  std::uint8_t* __restrict column = column_in_.data();
  std::uint8_t* __restrict active = active_.data();
  for (std::size_t x = 0; x < w; ++x) {
    const std::uint16_t top = std::max(std::max(l0[x], l1[x]), std::max(u0[x], u1[x]));
    column[x] = std::uint8_t(can & (top >= t));
  }
  for (std::size_t i = 0; i + 1 < w; ++i) active[i] = column[i] | column[i + 1];
  for (int i : back_touched_) active_[std::size_t(i)] = 1;
  if (k == 0) return;
  for (int s = prev_row_begin_[j]; s < prev_row_begin_[j + 1]; ++s) {
    std::fill(active_.begin() + prev_spans_[s].begin, active_.begin() + prev_spans_[s].end, 1);
  }
}

void SlabSweep::clear_below(int k, int j) {
  if (k == 0) return;
  for (int s = prev_row_begin_[j]; s < prev_row_begin_[j + 1]; ++s) {
    const SideSpan& span = prev_spans_[s];
    std::fill(below_.begin() + span.begin, below_.begin() + span.end, CubeSide{});
  }
}

void SlabSweep::reset_sides(std::vector<CubeSide>& sides, std::vector<int>& touched) {
  for (int i : touched) sides[std::size_t(i)] = CubeSide{};
  touched.clear();
}

// Every piece of the slab to its object (a new one when it reaches none of
// the slab below), and the top sides' owners from nodes to objects.
void SlabSweep::resolve() {
  const std::vector<ObjectSums> totals = nodes_.totals();
  for (int x = 0; x < nodes_.size(); ++x) {
    if (!nodes_.is_root(x)) continue;
    const int o = node_object_[x] >= 0 ? objects_->find(node_object_[x])
                                       : objects_->create(nodes_.root_key(x));
    objects_->member(o).add(totals[std::size_t(x)]);
    node_object_[x] = o;
  }
  auto object_of = [&](int node) { return node < 0 ? -1 : node_object_[nodes_.find(node)]; };
  top_objects_.clear();
  for (SideSpan& span : cur_spans_) {
    if (span.side.kind == CubeKind::Inside) {
      span.side.owner = object_of(span.side.owner);
      top_objects_.push_back(span.side.owner);
    }
  }
  for (int& owner : cur_top_.all_owners()) {
    owner = object_of(owner);
    if (owner >= 0) top_objects_.push_back(owner);
  }
}

int SlabSweep::new_node() {
  node_object_.push_back(-1);
  return nodes_.create(next_key_++);
}

void SlabSweep::join_nodes(int a, int b) {
  const int ra = nodes_.find(a), rb = nodes_.find(b);
  if (ra == rb) return;
  const int objects = merge_objects(node_object_[ra], node_object_[rb]);
  node_object_[nodes_.unite(ra, rb)] = objects;
}

void SlabSweep::link(int node, int object) {
  const int r = nodes_.find(node);
  node_object_[r] = merge_objects(node_object_[r], object);
}

int SlabSweep::merge_objects(int a, int b) {
  if (a < 0) return b;
  if (b < 0 || a == b) return a;
  return objects_->unite(a, b);
}

void SlabSweep::expose(int node, std::int64_t cells, double area, bool border) {
  ObjectSums& s = nodes_.member(node);
  s.area += double(cells) * area;
  s.border |= border;
}

}  // namespace pinhole::processing::dividing
