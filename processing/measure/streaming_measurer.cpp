// The streaming measurer: slices in, per-object volume and area out.
//
// Stage A - intake. push() validates a slice, records its z (times the axial
// scale) and keeps a compact copy of its pixels, prefiltered (2-D median) if
// asked: everything downstream, the auto iso included, sees the filtered data.
// Stage B - slice preparation, once the iso-level is known and a slab needs the
// slice: the pixels are padded by one background pixel all round, classified
// (in = value >= iso) and labelled into 2-D components (slice_labels.hpp).
// The virtual slices below index 0 and above depth-1 are pure background,
// placed one neighbouring z-step away.
// Stage C - slab measurement, as soon as both slices of a slab are present:
// the slab is polygonised (slab_polygonizer.hpp); the components of its two
// slices are joined where the surface joins them (in-in z-edges, out-out
// z-edges, and the diagonals of ambiguous side faces); every loop's triangles
// are summed (surface_integrals.hpp) into a patch keyed by the component of
// one of the loop's in-corners and the background component of one of its
// out-corners. The slices' pixels are released once both of their slabs are done.
// Stage D - assembly, at snapshot()/result(): labels are resolved to their
// sets (LabelForest, smallest key wins), and the patches are summed per
// object and per background component in slab order, so the bits do not depend
// on arrival order. An object's material volume is the sum over all its
// shells; its outer shell is the interface with the background component
// that gives the largest enclosed volume (the outside, as opposed to its
// cavities, whose interfaces enclose negative volume); the outer shell gives
// the enclosed volume, the area, the centroid and the sphericity.

#include "pinhole/processing/streaming_measurer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "measure/label_forest.hpp"
#include "measure/slab_polygonizer.hpp"
#include "measure/slice_labels.hpp"
#include "measure/surface_integrals.hpp"
#include "pinhole/processing/estimate_iso.hpp"

namespace pinhole::processing {

using mc::LabelForest;
using mc::PatchSums;

namespace {

template <class... Args>
[[noreturn]] void bad_input(const Args&... parts) {
  std::ostringstream os;
  os << "StreamingMeasurer: ";
  (os << ... << parts);
  throw std::invalid_argument(os.str());
}

struct PatchKey {
  std::uint64_t object, background;
  bool operator<(const PatchKey& o) const {
    return object != o.object ? object < o.object : background < o.background;
  }
  bool operator==(const PatchKey& o) const = default;
};
struct PatchKeyHash {
  std::size_t operator()(const PatchKey& k) const {
    return std::hash<std::uint64_t>()(k.object * 0x9E3779B97F4A7C15ull ^ k.background);
  }
};

// A slice once classified and labelled (stage B).
struct PreparedSlice {
  std::vector<float> values;       // padded
  std::vector<std::uint8_t> in;    // padded
  mc::SliceLabels labels;
};

struct SliceRecord {
  bool present = false;
  double z_um = 0;  // scaled by axial_scale
  std::vector<std::uint8_t> raw8;
  std::vector<std::uint16_t> raw16;
  std::unique_ptr<PreparedSlice> prepared;
  bool released = false;
};

struct SlabRecord {
  bool measured = false;
  std::vector<std::pair<PatchKey, PatchSums>> patches;  // sorted by key
};

}  // namespace

struct StreamingMeasurer::Impl {
  Grid grid;
  MeasureSettings settings;
  int pw = 0, ph = 0;  // padded size
  int bits = 0;        // fixed by the first slice
  std::vector<SliceRecord> slices;
  std::vector<SlabRecord> slabs;  // slab s (lower slice s, s = -1..depth-1) at s + 1
  int received = 0;
  int measured = 0;
  std::optional<double> iso;
  std::optional<IsoEstimate> iso_estimate;
  double data_min = std::numeric_limits<double>::infinity();
  double data_max = -std::numeric_limits<double>::infinity();
  LabelForest forest;
  struct NodeInfo {
    bool is_in = false;
    bool edge = false;  // in: touches the padding; out: contains padding
    std::uint64_t voxels = 0;
  };
  std::vector<NodeInfo> node_info;  // by forest node
  std::unique_ptr<PreparedSlice> virtual_slice;

  Impl(Grid g, MeasureSettings s) : grid(g), settings(std::move(s)) {
    if (grid.width < 1 || grid.height < 1) {
      bad_input("grid must be at least 1x1 pixels (got ", grid.width, "x", grid.height, ")");
    }
    if (grid.depth < 2) {
      bad_input("grid depth must be >= 2 slices to enclose a volume (got ", grid.depth, ")");
    }
    if (!(grid.pixel_x_um > 0) || !(grid.pixel_y_um > 0) || !std::isfinite(grid.pixel_x_um) ||
        !std::isfinite(grid.pixel_y_um)) {
      bad_input("pixel size must be finite and > 0 (got ", grid.pixel_x_um, " x ",
                grid.pixel_y_um, " um)");
    }
    if (!(settings.axial_scale > 0) || !std::isfinite(settings.axial_scale)) {
      bad_input("axial_scale must be finite and > 0 (got ", settings.axial_scale, ")");
    }
    if (settings.iso && !std::isfinite(*settings.iso)) {
      bad_input("iso must be finite (got ", *settings.iso, ")");
    }
    if (settings.blur_sigma_um) {
      for (double sigma : *settings.blur_sigma_um) {
        if (!(sigma >= 0) || !std::isfinite(sigma)) {
          bad_input("blur_sigma_um must be finite and >= 0 (got ", sigma, ")");
        }
      }
    }
    if (!(settings.min_object_um3 >= 0)) {
      bad_input("min_object_um3 must be >= 0 (got ", settings.min_object_um3, ")");
    }
    pw = grid.width + 2;
    ph = grid.height + 2;
    slices.resize(grid.depth);
    slabs.resize(grid.depth + 1);
    iso = settings.iso;
  }

  // Background value of the padding: below every iso, and 0 (no signal) when
  // the iso allows it.
  double pad_value() const { return *iso > 0 ? 0.0 : *iso - 1.0; }

  bool slice_ready(int k) const { return k < 0 || k >= grid.depth || slices[k].present; }
  double z_of(int k) const {
    if (k < 0) return 2 * slices[0].z_um - slices[1].z_um;
    if (k >= grid.depth) return 2 * slices[grid.depth - 1].z_um - slices[grid.depth - 2].z_um;
    return slices[k].z_um;
  }
  bool slab_ready(int s) const {
    if (s < -1 || s > grid.depth - 1 || slabs[s + 1].measured || !iso) return false;
    if (!slice_ready(s) || !slice_ready(s + 1)) return false;
    if (s == -1 && !slices[1].present) return false;  // z of the virtual slice
    if (s == grid.depth - 1 && !slices[grid.depth - 2].present) return false;
    return true;
  }

  void push(int k, double z_um, const SliceView& v) {
    if (k < 0 || k >= grid.depth) {
      bad_input("grid index ", k, " out of range [0, ", grid.depth, ")");
    }
    if (!std::isfinite(z_um)) bad_input("slice ", k, ": z_um is not finite (", z_um, ")");
    if (v.width != grid.width || v.height != grid.height) {
      bad_input("slice ", k, ": size ", v.width, "x", v.height, " does not match the grid ",
                grid.width, "x", grid.height);
    }
    if (v.bits != 8 && v.bits != 16) bad_input("slice ", k, ": bits must be 8 or 16 (got ", v.bits, ")");
    if (bits != 0 && v.bits != bits) {
      bad_input("slice ", k, ": ", v.bits, "-bit data in a ", bits, "-bit stack");
    }
    if (!v.data) bad_input("slice ", k, ": no pixel data");
    const std::size_t row_bytes = std::size_t(v.width) * (v.bits / 8);
    if (v.row_stride_bytes != 0 && v.row_stride_bytes < row_bytes) {
      bad_input("slice ", k, ": row stride ", v.row_stride_bytes, " < row size ", row_bytes);
    }
    if (slices[k].present) bad_input("slice ", k, " pushed twice");
    const double z = z_um * settings.axial_scale;
    for (int j = k - 1; j >= 0; --j) {
      if (!slices[j].present) continue;
      if (!(slices[j].z_um < z)) {
        bad_input("slice ", k, ": z ", z_um, " um is not above slice ", j, " (",
                  slices[j].z_um / settings.axial_scale, " um); z must increase with grid index");
      }
      break;
    }
    for (int j = k + 1; j < grid.depth; ++j) {
      if (!slices[j].present) continue;
      if (!(slices[j].z_um > z)) {
        bad_input("slice ", k, ": z ", z_um, " um is not below slice ", j, " (",
                  slices[j].z_um / settings.axial_scale, " um); z must increase with grid index");
      }
      break;
    }

    // Stage A: keep a compact copy.
    bits = v.bits;
    SliceRecord& rec = slices[k];
    const std::size_t stride = v.row_stride_bytes ? v.row_stride_bytes : row_bytes;
    const auto* src = static_cast<const std::uint8_t*>(v.data);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    if (bits == 8) {
      rec.raw8.resize(std::size_t(v.width) * v.height);
      for (int y = 0; y < v.height; ++y) {
        std::memcpy(&rec.raw8[std::size_t(y) * v.width], src + stride * y, row_bytes);
      }
      if (settings.prefilter == Prefilter::Median2D) {
        std::vector<std::uint8_t> filtered(rec.raw8.size());
        median_3x3(rec.raw8.data(), filtered.data(), v.width, v.height);
        rec.raw8.swap(filtered);
      }
      const auto [mn, mx] = std::minmax_element(rec.raw8.begin(), rec.raw8.end());
      lo = *mn;
      hi = *mx;
    } else {
      rec.raw16.resize(std::size_t(v.width) * v.height);
      for (int y = 0; y < v.height; ++y) {
        std::memcpy(&rec.raw16[std::size_t(y) * v.width], src + stride * y, row_bytes);
      }
      if (settings.prefilter == Prefilter::Median2D) {
        std::vector<std::uint16_t> filtered(rec.raw16.size());
        median_3x3(rec.raw16.data(), filtered.data(), v.width, v.height);
        rec.raw16.swap(filtered);
      }
      const auto [mn, mx] = std::minmax_element(rec.raw16.begin(), rec.raw16.end());
      lo = *mn;
      hi = *mx;
    }
    data_min = std::min(data_min, lo);
    data_max = std::max(data_max, hi);
    rec.present = true;
    rec.z_um = z;
    ++received;

    if (!iso && received == grid.depth) resolve_auto_iso();
    if (!iso) return;
    // Slabs this slice (or its z) may have completed, in grid order.
    for (int s : {-1, k - 1, k, grid.depth - 1}) {
      if (slab_ready(s)) measure_slab(s);
    }
    if (complete_now()) {
      for (int s = -1; s < grid.depth; ++s) {
        if (slab_ready(s)) measure_slab(s);
      }
    }
  }

  bool complete_now() const { return received == grid.depth; }

  // Auto iso: resolved from the whole stack, once it is complete, so that it is
  // the same for every arrival order (correctness over latency: slices are held
  // until then).
  void resolve_auto_iso() {
    std::vector<SliceView> views(grid.depth);
    for (int k = 0; k < grid.depth; ++k) {
      const SliceRecord& r = slices[k];
      views[k] = SliceView{grid.width, grid.height, bits,
                           bits == 8 ? static_cast<const void*>(r.raw8.data())
                                     : static_cast<const void*>(r.raw16.data()),
                           0};
    }
    iso_estimate = estimate_iso(views);
    // An invalid estimate (no contrast) still gives a level: above the data,
    // so the result is an empty, flagged one.
    iso = iso_estimate->valid ? iso_estimate->iso : data_max + 1.0;
  }

  PreparedSlice& prepare(int k) {
    if (k < 0 || k >= grid.depth) {
      if (!virtual_slice) {
        virtual_slice = std::make_unique<PreparedSlice>();
        virtual_slice->values.assign(std::size_t(pw) * ph, float(pad_value()));
        virtual_slice->in.assign(std::size_t(pw) * ph, 0);
        virtual_slice->labels = mc::label_slice(virtual_slice->values.data(),
                                                virtual_slice->in.data(), pw, ph, *iso,
                                                settings.ambiguity);
      }
      register_labels(k, virtual_slice->labels, false);
      return *virtual_slice;
    }
    SliceRecord& rec = slices[k];
    if (rec.prepared) return *rec.prepared;
    auto p = std::make_unique<PreparedSlice>();
    p->values.assign(std::size_t(pw) * ph, float(pad_value()));
    p->in.assign(std::size_t(pw) * ph, 0);
    const double level = *iso;
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        const std::size_t src = std::size_t(y) * grid.width + x;
        const float v = bits == 8 ? float(rec.raw8[src]) : float(rec.raw16[src]);
        const std::size_t dst = std::size_t(y + 1) * pw + x + 1;
        p->values[dst] = v;
        p->in[dst] = double(v) >= level;
      }
    }
    rec.raw8 = {};
    rec.raw16 = {};
    p->labels = mc::label_slice(p->values.data(), p->in.data(), pw, ph, level, settings.ambiguity);
    register_labels(k, p->labels, k == 0 || k == grid.depth - 1);
    rec.prepared = std::move(p);
    return *rec.prepared;
  }

  void register_labels(int k, const mc::SliceLabels& labels, bool end_slice) {
    for (int l = 0; l < labels.count; ++l) {
      const int node = forest.add(LabelForest::key(k, l));
      if (std::size_t(node) >= node_info.size()) {
        node_info.push_back(NodeInfo{labels.is_in[l] != 0,
                                     labels.edge[l] != 0 || (end_slice && labels.is_in[l]) ||
                                         (k < 0 || k >= grid.depth),
                                     labels.voxels[l]});
      }
    }
  }

  // Stage C.
  void measure_slab(int s) {
    PreparedSlice& lower = prepare(s);
    PreparedSlice& upper = prepare(s + 1);
    const mc::SliceLabels& ll = lower.labels;
    const mc::SliceLabels& ul = upper.labels;

    // Joins across the slab: pairs of (lower label, upper label) of the same class.
    std::vector<std::pair<int, int>> joins;
    auto join = [&](int lower_label, int upper_label) {
      if (joins.empty() || joins.back() != std::pair{lower_label, upper_label}) {
        joins.emplace_back(lower_label, upper_label);
      }
    };
    const std::size_t n = std::size_t(pw) * ph;
    for (std::size_t p = 0; p < n; ++p) {
      if (lower.in[p] == upper.in[p]) join(ll.label[p], ul.label[p]);
    }

    mc::SlabInput in;
    in.lower = lower.values.data();
    in.upper = upper.values.data();
    in.lower_in = lower.in.data();
    in.upper_in = upper.in.data();
    in.padded_width = pw;
    in.padded_height = ph;
    in.x0_um = -grid.pixel_x_um;
    in.y0_um = -grid.pixel_y_um;
    in.pixel_x_um = grid.pixel_x_um;
    in.pixel_y_um = grid.pixel_y_um;
    in.z_lower_um = z_of(s);
    in.z_upper_um = z_of(s + 1);
    in.iso = *iso;
    in.vertices = settings.vertices;
    in.ambiguity = settings.ambiguity;

    auto label_at = [&](int cx, int cy, int corner) {
      const int* o = mc::kCornerOffset[corner];
      const std::size_t p = std::size_t(cy + o[1]) * pw + cx + o[0];
      return o[2] ? std::pair{s + 1, ul.label[p]} : std::pair{s, ll.label[p]};
    };

    std::unordered_map<PatchKey, std::size_t, PatchKeyHash> index;
    std::vector<std::pair<PatchKey, PatchSums>> patches;
    PatchKey last_key{~0ull, ~0ull};
    std::size_t last_index = 0;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> side_joins;

    mc::polygonize_slab(
        in,
        [&](const mc::CubeLoop& loop) {
          const auto [in_slice, in_label] = label_at(loop.cube_x, loop.cube_y,
                                                     loop.entry->loop_in_corner[loop.loop]);
          const auto [out_slice, out_label] = label_at(loop.cube_x, loop.cube_y,
                                                       loop.entry->loop_out_corner[loop.loop]);
          const PatchKey key{LabelForest::key(in_slice, in_label),
                             LabelForest::key(out_slice, out_label)};
          if (!(key == last_key)) {
            auto [it, inserted] = index.try_emplace(key, patches.size());
            if (inserted) {
              PatchSums sums;
              sums.origin = {in.x0_um + loop.cube_x * in.pixel_x_um,
                             in.y0_um + loop.cube_y * in.pixel_y_um, in.z_lower_um};
              patches.emplace_back(key, sums);
            }
            last_key = key;
            last_index = it->second;
          }
          PatchSums& sums = patches[last_index].second;
          const auto& vtx = *loop.vertex;
          for (int t = loop.entry->loop_triangle_begin[loop.loop];
               t < loop.entry->loop_triangle_begin[loop.loop + 1]; ++t) {
            const auto& tri = loop.entry->triangles[t];
            sums.add_triangle(vtx[tri[0]], vtx[tri[1]], vtx[tri[2]]);
          }
        },
        [&](int cx, int cy, int face, bool join_in) {
          // The diagonal that the face decision connects: in-corners when
          // joined, out-corners otherwise.
          const int* fc = mc::kFaceCorners[face];
          auto corner_in = [&](int corner) {
            const int* o = mc::kCornerOffset[corner];
            const std::size_t p = std::size_t(cy + o[1]) * pw + cx + o[0];
            return (o[2] ? upper.in[p] : lower.in[p]) != 0;
          };
          const bool first_in = corner_in(fc[0]);
          const bool use_first = first_in == join_in;
          const int a = use_first ? fc[0] : fc[1], b = use_first ? fc[2] : fc[3];
          const auto [sa, la] = label_at(cx, cy, a);
          const auto [sb, lb] = label_at(cx, cy, b);
          side_joins.emplace_back(LabelForest::key(sa, la), LabelForest::key(sb, lb));
        });

    std::sort(joins.begin(), joins.end());
    joins.erase(std::unique(joins.begin(), joins.end()), joins.end());
    for (const auto& [a, b] : joins) {
      forest.unite(forest.node(LabelForest::key(s, a)), forest.node(LabelForest::key(s + 1, b)));
    }
    for (const auto& [a, b] : side_joins) forest.unite(forest.node(a), forest.node(b));

    std::sort(patches.begin(), patches.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    SlabRecord& slab = slabs[s + 1];
    slab.patches = std::move(patches);
    slab.measured = true;
    ++measured;

    // Release slices whose two slabs are both done.
    for (int k : {s, s + 1}) {
      if (k < 0 || k >= grid.depth) continue;
      if (slabs[k].measured && slabs[k + 1].measured) {
        slices[k].prepared.reset();
        slices[k].released = true;
      }
    }
  }

  // Stage E - blur-bias correction. A Gaussian blur of covariance S moves the
  // half-maximum surface of a convex shape inwards by about d = s_n^2 H
  // (s_n^2 = n^T S n, H = mean curvature). The volume then reads low by the
  // integral of d and the area by the integral of 2 H d. H is taken as that of
  // the shell's equivalent sphere, H = A / (3 |V|); s_n^2 integrates exactly
  // from the patch's normal spread. A cavity shell (negative volume) is
  // concave seen from the material: its hole reads small, so the correction
  // enlarges it (the sign follows the shell's volume).
  std::pair<double, double> blur_correction(const PatchSums& shell) const {
    const auto& sigma = *settings.blur_sigma_um;
    const double sz = sigma[2] * settings.axial_scale;
    const double spread =
        sigma[0] * sigma[0] * shell.nn[0] + sigma[1] * sigma[1] * shell.nn[1] + sz * sz * shell.nn[2];
    if (shell.volume == 0 || shell.area <= 0) return {0.0, 0.0};
    const double h = shell.area / (3 * std::abs(shell.volume));
    return {std::copysign(h * spread, shell.volume), 2 * h * h * spread};
  }

  // Stage D.
  MeasurementResult assemble(bool final) const {
    MeasurementResult res;
    res.slices_received = received;
    res.slabs_measured = measured;
    res.slabs_total = grid.depth + 1;
    res.final = final;
    res.iso_resolved = iso.has_value();
    res.iso = iso.value_or(0.0);
    if (received > 0) {
      res.data_min = data_min;
      res.data_max = data_max;
    }
    if (!iso) {
      res.warnings.push_back("auto iso is resolved once the stack is complete (" +
                             std::to_string(received) + "/" + std::to_string(grid.depth) +
                             " slices)");
      return res;
    }
    if (iso_estimate && !iso_estimate->valid) {
      res.warnings.push_back("auto iso failed: " + iso_estimate->note);
    } else if (iso_estimate && !iso_estimate->note.empty()) {
      res.warnings.push_back("auto iso: " + iso_estimate->note);
    }
    if (received > 0 && *iso > data_max) {
      std::ostringstream os;
      os << "iso " << *iso << " is above the data maximum " << data_max
         << ": no voxel is in, nothing to measure";
      res.warnings.push_back(os.str());
    } else if (received > 0 && *iso <= data_min) {
      std::ostringstream os;
      os << "iso " << *iso << " is at or below the data minimum " << data_min
         << ": every voxel is in, the stack is one object cut by the border";
      res.warnings.push_back(os.str());
    }

    struct Shell {
      PatchSums sums;
      bool started = false;
    };
    struct Object {
      std::uint64_t voxels = 0;
      bool border = false;
      bool open = false;
      bool has_origin = false;
      mc::Vec3 origin;
      double volume = 0;
      std::map<std::uint64_t, Shell> shells;  // by background root key
    };
    std::map<std::uint64_t, Object> objects;  // by root key: (min z, raster order)
    for (std::size_t node = 0; node < forest.size(); ++node) {
      const NodeInfo& info = node_info[node];
      if (!info.is_in) continue;
      Object& o = objects[forest.key_of(forest.find(int(node)))];
      o.voxels += info.voxels;
      o.border = o.border || info.edge;
      const int k = LabelForest::slice_of(forest.key_of(int(node)));
      if (!slabs[k].measured || !slabs[k + 1].measured) o.open = true;
    }
    for (const SlabRecord& slab : slabs) {
      if (!slab.measured) continue;
      for (const auto& [key, sums] : slab.patches) {
        Object& o = objects[forest.root_key(key.object)];
        if (!o.has_origin) {
          o.origin = sums.origin;
          o.has_origin = true;
        }
        Shell& shell = o.shells[forest.root_key(key.background)];
        if (!shell.started) {
          shell.sums = PatchSums{};
          shell.sums.origin = o.origin;
          shell.started = true;
        }
        shell.sums.merge(sums);
      }
    }
    std::vector<ObjectMeasurement> listed;
    for (auto& [root, o] : objects) {
      if (o.shells.empty()) continue;
      const Shell* outer = nullptr;
      double volume = 0;
      for (const auto& [bg, shell] : o.shells) {
        volume += shell.sums.volume;
        if (!outer || shell.sums.volume > outer->sums.volume) outer = &shell;
      }
      ObjectMeasurement m;
      // Blur-bias correction (stage E), shell by shell.
      double outer_dv = 0, outer_da = 0;
      if (settings.blur_sigma_um) {
        for (const auto& [bg, shell] : o.shells) {
          const auto [dv, da] = blur_correction(shell.sums);
          m.volume_correction_um3 += dv;
          if (&shell == outer) {
            outer_dv = dv;
            outer_da = da;
          }
        }
      }
      m.volume_um3 = volume + m.volume_correction_um3;
      m.enclosed_volume_um3 = outer->sums.volume + outer_dv;
      m.area_um2 = outer->sums.area + outer_da;
      m.area_correction_um2 = outer_da;
      const PatchSums& os = outer->sums;
      for (int i = 0; i < 3; ++i) {
        const double origin_i = i == 0 ? o.origin.x : i == 1 ? o.origin.y : o.origin.z;
        m.centroid_um[i] = os.volume != 0 ? origin_i + os.q[i] / os.volume : origin_i;
        m.bbox_min_um[i] = os.lo[i];
        m.bbox_max_um[i] = os.hi[i];
      }
      m.voxels = o.voxels;
      m.sphericity = m.area_um2 > 0 && m.enclosed_volume_um3 > 0
                         ? std::cbrt(std::numbers::pi) * std::pow(6.0 * m.enclosed_volume_um3, 2.0 / 3.0) /
                               m.area_um2
                         : 0.0;
      m.touches_border = o.border;
      m.closed = !o.open;
      if (m.volume_um3 < settings.min_object_um3) {
        ++res.small_objects;
        continue;
      }
      m.id = int(listed.size()) + 1;
      listed.push_back(m);
    }
    res.objects = std::move(listed);
    return res;
  }
};

StreamingMeasurer::StreamingMeasurer(Grid grid, MeasureSettings settings)
    : impl_(std::make_unique<Impl>(grid, std::move(settings))) {}
StreamingMeasurer::~StreamingMeasurer() = default;
StreamingMeasurer::StreamingMeasurer(StreamingMeasurer&&) noexcept = default;
StreamingMeasurer& StreamingMeasurer::operator=(StreamingMeasurer&&) noexcept = default;

void StreamingMeasurer::push(int grid_index, double z_um, const SliceView& slice) {
  impl_->push(grid_index, z_um, slice);
}

bool StreamingMeasurer::complete() const { return impl_->complete_now(); }

MeasurementResult StreamingMeasurer::snapshot() const {
  return impl_->assemble(impl_->complete_now());
}

MeasurementResult StreamingMeasurer::result() const {
  if (!impl_->complete_now()) {
    throw std::logic_error("StreamingMeasurer::result: stack incomplete (" +
                           std::to_string(impl_->received) + "/" +
                           std::to_string(impl_->grid.depth) + " slices); use snapshot()");
  }
  return impl_->assemble(true);
}

}  // namespace pinhole::processing
