// The streaming measurer: slices in, per-object volume and area out. This
// file is the orchestration; each stage is a file of its own:
//   A  intake, and the slices that wait ............ slice_intake.hpp
//      the 3-D prefilter, and live smoothing ...... prefilter_3d.hpp, live_smoothing.hpp
//      the iso-level ............................... level_resolution.hpp, object_levels.hpp
//   B  slice preparation (classification, labels) .. slice_preparation.hpp
//   C  slab measurement ............................ slab_measurement.hpp
//      parallel scheduling of B and C .............. parallel_scheduler.hpp
//   E  blur-bias correction ........................ blur_correction.hpp
//   D  object assembly ............................. object_assembly.hpp
// A slice's way through them is its SliceState (slice_record.hpp).

#include "pinhole/processing/streaming_measurer.hpp"

#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "measure/bad_input.hpp"
#include "measure/measurer_input_check.hpp"
#include "measure/blur_correction.hpp"
#include "measure/label_forest.hpp"
#include "measure/level_resolution.hpp"
#include "measure/live_smoothing.hpp"
#include "measure/object_assembly.hpp"
#include "measure/object_levels.hpp"
#include "measure/parallel_scheduler.hpp"
#include "measure/prefilter_3d.hpp"
#include "measure/slab_measurement.hpp"
#include "measure/slab_record.hpp"
#include "measure/slice_intake.hpp"
#include "measure/slice_preparation.hpp"
#include "measure/slice_record.hpp"

namespace pinhole::processing {

using namespace mc;

struct StreamingMeasurer::Impl final : SlabStages {
  const Grid grid;
  const MeasureSettings settings;
  SliceTable slices;
  std::vector<SlabRecord> slabs;  // slab s (lower slice s, s = -1..depth-1) at s + 1
  int measured = 0;
  SliceIntake intake;
  Prefilter3D prefilter;
  LiveSmoothing live;
  LevelResolution level;
  // The blur covariance when the blur correction is on: the PSF's plus the
  // gaussian-3d prefilter's lateral part.
  std::optional<std::array<double, 3>> blur_variance;
  std::optional<BlurCorrection> blur;
  std::optional<ObjectLevels> object_levels;
  std::optional<SlabContext> slab_context;  // once the level is known
  LabelForest forest;
  std::vector<ComponentInfo> components;  // by forest node
  std::unique_ptr<PreparedSlice> virtual_slice;
  std::shared_ptr<MeasureWorkers> workers;  // threads > 1 (before what gives buffers back to it)
  PreparedSliceBuffers prepared_buffers{runtime::SpareBuffers<std::uint8_t>::kKept};
  std::vector<std::unique_ptr<SlabWork>> spare_work;  // one thread's
  std::unique_ptr<ParallelScheduler> scheduler;       // threads > 1
  ParallelScheduler* parallel = nullptr;              // scheduler, while it schedules
  std::vector<std::unique_ptr<SliceStore>> finished_stores;  // let go with the measurer
  std::vector<int> usable_scratch;

  Impl(Grid g, MeasureSettings s, std::unique_ptr<SliceStore> store, std::shared_ptr<MeasureWorkers> given)
      : grid(g),
        settings(checked_measurer_input(g, s)),
        slices(g),
        slabs(std::size_t(g.depth) + 1),
        intake(slices, settings, std::move(store)),
        prefilter(grid, settings),
        live(slices, intake, prefilter,
             prefilter.gaussian() && !settings.iso && settings.auto_iso_stride == 1),
        level(slices, settings) {
    if (settings.blur_sigma_um) {
      const auto& sg = *settings.blur_sigma_um;
      const double sz = sg[2] * settings.axial_scale;
      blur_variance = std::array<double, 3>{sg[0] * sg[0], sg[1] * sg[1], sz * sz};
    }
    if (prefilter.gaussian()) {
      auto v = blur_variance.value_or(std::array<double, 3>{0, 0, 0});
      v[0] += prefilter.filter().variance_x_um2();
      v[1] += prefilter.filter().variance_y_um2();
      blur_variance = v;
    }
    if (blur_variance) blur.emplace(*blur_variance);
    if (settings.threads > 1) {
      workers = given ? std::move(given) : std::make_shared<MeasureWorkers>();
      scheduler = std::make_unique<ParallelScheduler>(settings.threads, grid.depth, *this, slabs, workers->parts());
      parallel = scheduler.get();
      const std::size_t spares = scheduler->spare_buffers(runtime::SpareBuffers<std::uint8_t>::kKept);
      intake.keep_spares(spares);
      prepared_buffers.go_parallel(spares, workers->parts().prepared);
    }
    if (level.known()) level_known();
  }

  ~Impl() {
    if (!scheduler) return;
    scheduler->wait_all();
    for (SliceRecord& rec : slices.slices) prepared_buffers.give_back(std::move(rec.prepared), true);
    scheduler->give_back_held();  // for the workers' next measurer
  }

  double iso() const { return *level.iso(); }
  // Background value of the padding: below every iso, and 0 (no signal) when
  // the iso allows it.
  double pad_value() const { return iso() > 0 ? 0.0 : iso() - 1.0; }

  void level_known() {
    slab_context = SlabContext::of(grid, settings, iso(), object_levels.has_value(), blur.has_value());
  }

  bool slice_ready(int k) const { return k < 0 || k >= grid.depth || slices[k].usable(); }
  bool slab_ready(int s) const {
    if (s < -1 || s > grid.depth - 1 || slabs[std::size_t(s + 1)].started || !level.known()) return false;
    if (!slice_ready(s) || !slice_ready(s + 1)) return false;
    if (s == -1 && !slices[1].present()) return false;  // z of the virtual slice
    if (s == grid.depth - 1 && !slices[grid.depth - 2].present()) return false;
    return true;
  }

  std::function<void(int)> slabs_listener;
  void push(int k, double z_um, const SliceView& v, std::shared_ptr<const void> owner) {
    const int measured_before = measured;
    push_and_measure(k, z_um, v, std::move(owner));
    if (slabs_listener && measured != measured_before) slabs_listener(measured);
  }
  void push_and_measure(int k, double z_um, const SliceView& v, std::shared_ptr<const void> owner) {
    intake.check(k, z_um, v);
    intake.keep(k, z_um, v, std::move(owner));
    SliceRecord& rec = slices[k];
    // Its range: here, or while it is classified when that is next (the iso
    // known, no 3-D prefilter): one pass over the pixels, not two.
    rec.range_pending = level.known() && !prefilter.active();
    if (!rec.range_pending) intake.add_range(intake.range_of(k));
    const bool resolving =
        !level.known() && level.is_sample(k) &&
        level.sample_arrived(SliceView{grid.width, grid.height, slices.bits, rec.pixels(slices.bits), 0});
    // With a store, a slice that would wait goes there: for the level, or,
    // the level known, for a neighbour (pass 1 of a multi-pass scan). Read
    // back when the level resolves and a neighbour is present.
    if (live.on() && k != live.next()) live.abandon();
    if (intake.store() && !resolving && !slices.complete() && (!level.known() || !slices.neighbour_present(k))) {
      intake.to_store(k, live.on());  // (live: the smoother reads them until it lets them go)
    }
    if (live.on() && slices.bits == 8) {
      // (The reach is read at the second slice, which gives the z step.)
      live.count(k, k == 1 ? level.plateau_reach_z(slices[1].z_um - slices[0].z_um) : 0);
    }
    if (live.on() && !live.smooth(k)) live.abandon();
    if (resolving) resolve_level();
    if (!level.known()) return;
    // Hand the slice downstream: to stage B, or to the 3-D prefilter, whose
    // output is usable once its window is complete; once an auto iso
    // resolves, every slice held for it, one at a time, each measured as far
    // as it goes before the next. (Without a store, held slices whose
    // neighbours are missing, pass 1 of a dual pass, are fed at once too:
    // waiting for them would spread the smoothing over pass 2, whose pushes
    // would then cost more than the frames and end the scan behind. With a
    // store that is the price of the memory bound.)
    if (!resolving) {
      if (!rec.stored()) feed(k);
      for (int j : {k - 1, k + 1}) {
        if (j >= 0 && j < grid.depth && slices[j].stored()) feed_from_store(j);
      }
    } else if (live.on()) {
      measure_live();
    } else {
      for (int j = 0; j < grid.depth; ++j) {
        if (!slices[j].present()) continue;
        if (!slices[j].stored()) {
          feed(j);
        } else if (!slices.complete() && !slices.neighbour_present(j)) {
          continue;  // waits for a neighbour, still in the store
        } else {
          feed_from_store(j);
        }
      }
    }
    if (slices.complete()) {
      for (int j = 0; j < grid.depth; ++j) {
        if (slices[j].stored()) feed_from_store(j);  // (none: each went back with its first neighbour)
      }
      // Nothing waits any more. The stores are let go with the measurer, not
      // now: closing a spill file frees its page cache, which the final
      // result need not wait for.
      if (auto s = intake.let_go_of_store()) finished_stores.push_back(std::move(s));
      live.let_go_of_stores(finished_stores);
      for (int s = -1; s < grid.depth; ++s) {
        if (slab_ready(s)) start_slab(s);
      }
      drain();  // the result is final when the last push returns
    } else if (parallel) {
      parallel->form_chunks(parallel->idle());
      parallel->commit_finished();
    }
  }

  void resolve_level() {
    LevelResolution::Outcome out = level.resolve(intake, live, prefilter, slices, blur_variance);
    object_levels = out.object_levels;
    if (out.roughness && blur) blur->set_roughness(*out.roughness);
    if (out.clip && blur) blur->set_clip(*out.clip);
    level_known();
  }

  void feed_from_store(int k) {
    intake.restore(k);
    feed(k);
  }
  // Slice j downstream, with whatever that makes usable.
  void feed(int j) {
    std::vector<int>& usable = usable_scratch;
    usable.clear();
    if (prefilter.active()) {
      smooth(j, usable);
    } else {
      usable.push_back(j);
    }
    advance(usable);
  }
  // A 3-D prefilter: hands slice k to it, its pixels read where they are
  // (with gaussian-3d and an auto iso the clipped voxels restored), and
  // collects the slices this made ready. The pixels are dropped when the
  // filter releases them.
  void smooth(int k, std::vector<int>& usable) {
    SliceRecord& rec = slices[k];
    const int bits = slices.bits;
    if (prefilter.restores_clipped()) {
      rec.clip_deltas = prefilter.clip_deltas(bits, rec.pixels(bits), grid.width, grid.height);
    }
    rec.become(SliceState::Fed);
    for (int j : prefilter.filter().add(k, rec.z_um, filters::SliceInput::view(bits, rec.pixels(bits)))) {
      usable.push_back(j);
    }
    drop_released();
  }
  void drop_released() {
    for (int j : prefilter.filter().take_released()) {
      intake.drop_pixels(slices[j]);
      filters::SliceSmoother::Deltas().swap(slices[j].clip_deltas);
    }
  }
  // Prepares the usable slices at once, not when a slab first needs them: in
  // a dual-pass scan a pass-1 slice waits for its pass-2 neighbours, and
  // preparing it then would put three slices' work into one pass-2 push.
  // Then starts the slabs they (or this z) may have completed. A 3-D
  // prefilter's slices are taken from it here, one at a time, each measured
  // before the next is finished: the stack's last push completes the last
  // few windows at once.
  void advance(const std::vector<int>& usable) {
    for (int j : usable) {
      if (prefilter.active()) {
        slices[j].smoothed = prefilter.filter().take(j);
        slices[j].smoothing_variance_z = prefilter.filter().variance_z_um2(j);
        prefilter.add_clip_deltas(j, slices, slices[j].smoothed);
        drop_released();
      }
      measure_from(j);
    }
    if (parallel) parallel->form_chunks(false);
  }
  // Slice j is final: prepared, with the slabs it completes.
  void measure_from(int j) {
    start_prepare(j);
    for (int s : {-1, j - 1, j, grid.depth - 1}) {
      if (slab_ready(s)) start_slab(s);
    }
  }
  // The level known (the last slice in): every slice measured from the live
  // smoothing's store, one at a time in z order, on this thread even in
  // parallel mode: nothing was measured before the level, so the parallel
  // mode's buffers would all be fresh memory here, whose first touch costs
  // more than a second thread saves; one thread reuses two buffers. The same
  // bits either way.
  void measure_live() {
    ParallelScheduler* const was = std::exchange(parallel, nullptr);  // (nothing is in flight)
    for (int j = 0; j < grid.depth; ++j) {
      SliceRecord& r = slices[j];
      intake.drop_pixels(r);  // (the last slice's, kept for the level)
      r.smoothed = live.load(j);
      measure_from(j);
    }
    parallel = was;
    for (SliceRecord& r : slices.slices) filters::SliceSmoother::Deltas().swap(r.clip_deltas);
    live.finish();
  }

  // Stage B.
  void start_prepare(int k) {
    slices[k].become(SliceState::Usable);
    if (parallel) {
      parallel->slice_usable(k);  // chunked by form_chunks()
      return;
    }
    std::unique_ptr<PreparedSlice> p = prepared_buffers.take();
    prepare(k, *p, p->in);
    commit_prepared(k, std::move(p));
  }
  SliceSamples samples_of(int k) const {
    return slices.samples_of(k, prefilter.active(), double(float(pad_value())));  // (the pad as the float it always was)
  }
  void prepare(int k, PreparedSlice& p, SliceMask& mask) const override {
    prepare_slice(samples_of(k), iso(), settings.ambiguity, slices[k].range_pending, p, mask);
  }
  void commit_prepared(int k, std::unique_ptr<PreparedSlice> p) override {
    if (p->range) intake.add_range(*p->range);
    slices[k].range_pending = false;
    register_labels(k, p->labels, k == 0 || k == grid.depth - 1);
    slices[k].prepared = std::move(p);
  }
  const PreparedSlice* prepared_or_virtual(int k) override {
    if (k < 0 || k >= grid.depth) return &virtual_prepared();
    return slices[k].prepared.get();  // null until committed
  }
  const PreparedSlice& virtual_prepared() {
    if (!virtual_slice) {
      virtual_slice =
          prepare_virtual_slice(samples_of(-1), grid.width + 2, grid.height + 2, iso(), settings.ambiguity);
    }
    return *virtual_slice;
  }
  void register_labels(int k, const SliceLabels& labels, bool end_slice) {
    if (k >= 0 && k < grid.depth && !slices[k].step_anchors.empty()) {
      anchor_step_labels(slices[k], labels, grid.width);
    }
    for (int l = 0; l < labels.count; ++l) {
      const int node = forest.add(LabelForest::key(k, l));
      if (std::size_t(node) >= components.size()) {
        components.push_back(ComponentInfo{
            labels.is_in[l] != 0,
            labels.edge[l] != 0 || (end_slice && labels.is_in[l]) || (k < 0 || k >= grid.depth),
            labels.voxels[l]});
      }
    }
  }

  // Stage C.
  void measure(int s, const PreparedSlice& lower, const PreparedSlice& upper, SlabWork& w) const override {
    SlabPlace place;
    place.s = s;
    place.z_lower_um = slices.z_of(s);
    place.z_upper_um = slices.z_of(s + 1);
    if (blur) {
      place.blur_variance =
          blur->variance_at(0.5 * (slices.smoothing_variance_z(s) + slices.smoothing_variance_z(s + 1)));
    }
    measure_slab(*slab_context, place, lower, upper, w);
  }
  // Slab s can be measured (both slices present and final): now, or, in
  // parallel mode, in its slices' chunk or on its own once both are prepared.
  void start_slab(int s) {
    slabs[std::size_t(s + 1)].started = true;
    if (parallel) {
      parallel->submit_slab_if_prepared(s);
      return;
    }
    std::unique_ptr<SlabWork> w = spare_work.empty() ? std::make_unique<SlabWork>() : std::move(spare_work.back());
    if (!spare_work.empty()) spare_work.pop_back();
    measure(s, *prepared_or_virtual(s), *prepared_or_virtual(s + 1), *w);
    commit_slab(s, *w);
    spare_work.push_back(std::move(w));
  }
  // The commit (the caller's thread): slab s's joins into the forest, its
  // patches and mesh into its record, its edges to its slices; then whatever
  // this completes (edge pairs, folds, released slices).
  void commit_slab(int s, SlabWork& w) override {
    if (s < 0) register_labels(s, virtual_prepared().labels, false);
    if (s + 1 >= grid.depth) register_labels(s + 1, virtual_prepared().labels, false);
    for (const auto& [a, b] : w.joins) {
      forest.unite(forest.node(LabelForest::key(s, a)), forest.node(LabelForest::key(s + 1, b)));
    }
    for (const auto& [a, b] : w.side_joins) forest.unite(forest.node(a), forest.node(b));
    SlabRecord& slab = slabs[std::size_t(s + 1)];
    slab.patches = std::move(w.sorted);
    slab.mesh = std::move(w.mesh);
    slab.measured = true;
    ++measured;
    if (blur) blur->slab_measured(s, w.edges, slices, slabs);
    // Release slices whose two slabs are both done.
    for (int k : {s, s + 1}) {
      if (k < 0 || k >= grid.depth) continue;
      if (slabs[std::size_t(k)].measured && slabs[std::size_t(k) + 1].measured) release_slice(k);
    }
  }
  void release_slice(int k) {
    SliceRecord& rec = slices[k];
    prepared_buffers.give_back(std::move(rec.prepared), parallel != nullptr);
    // A 3-D prefilter's input may still be in another slice's window: the
    // filter releases it (drop_released()).
    if (prefilter.active()) {
      prefilter.filter().recycle(rec.smoothed);
    } else {
      intake.drop_pixels(rec);
    }
    rec.become(SliceState::Released);
  }
  void drain() {
    if (parallel) parallel->drain();
  }

  // Stage D.
  MeasurementResult assemble(bool final, std::map<std::uint64_t, int>* ids = nullptr) const {
    MeasurementResult res;
    res.slices_received = slices.received;
    res.slabs_measured = measured;
    res.slabs_total = grid.depth + 1;
    res.final = final;
    if (slices.received > 0) {
      res.data_min = intake.data_min();
      res.data_max = intake.data_max();
    }
    level.report(res, slices.received, intake.data_min(), intake.data_max());
    if (!level.known()) return res;
    if (blur && blur->unpaired_edges() > 0) {
      // Cannot happen on the generated case table (every edge has two
      // triangles); say so rather than silently under-correct.
      res.warnings.push_back("blur correction: " + std::to_string(blur->unpaired_edges()) +
                             " mesh edges without a partner triangle; correction incomplete");
    }
    const AssemblyInput in{forest,
                           components,
                           slabs,
                           slices,
                           iso(),
                           settings.min_object_um3,
                           blur ? &*blur : nullptr,
                           object_levels ? &*object_levels : nullptr};
    assemble_objects(in, res, ids);
    return res;
  }
  SurfaceMesh build_mesh() const {
    std::map<std::uint64_t, int> ids;
    assemble(true, &ids);
    return assemble_mesh(slabs, forest, ids);
  }
};

StreamingMeasurer::StreamingMeasurer(Grid grid, MeasureSettings settings, std::unique_ptr<SliceStore> store,
                                     std::shared_ptr<MeasureWorkers> workers)
    : impl_(std::make_unique<Impl>(grid, settings, std::move(store), std::move(workers))) {}
StreamingMeasurer::~StreamingMeasurer() = default;
StreamingMeasurer::StreamingMeasurer(StreamingMeasurer&&) noexcept = default;
StreamingMeasurer& StreamingMeasurer::operator=(StreamingMeasurer&&) noexcept = default;

void StreamingMeasurer::push(int grid_index, double z_um, const SliceView& slice) {
  impl_->push(grid_index, z_um, slice, nullptr);
}

void StreamingMeasurer::push(int grid_index, double z_um, const SliceView& slice,
                             std::shared_ptr<const void> keep_alive) {
  if (!keep_alive) throw std::invalid_argument("StreamingMeasurer: push without an owner for the pixels");
  impl_->push(grid_index, z_um, slice, std::move(keep_alive));
}

bool StreamingMeasurer::complete() const { return impl_->slices.complete(); }

MeasurementResult StreamingMeasurer::snapshot() {
  impl_->drain();
  return impl_->assemble(impl_->slices.complete());
}

MeasurementResult StreamingMeasurer::measured_so_far() const { return impl_->assemble(impl_->slices.complete()); }

void StreamingMeasurer::on_slabs_measured(std::function<void(int)> listener) {
  impl_->slabs_listener = std::move(listener);
}

MeasurementResult StreamingMeasurer::result() const {
  if (!impl_->slices.complete()) {
    throw std::logic_error("StreamingMeasurer::result: stack incomplete (" + std::to_string(impl_->slices.received) +
                           "/" + std::to_string(impl_->grid.depth) + " slices); use snapshot()");
  }
  impl_->drain();
  return impl_->assemble(true);
}

SurfaceMesh StreamingMeasurer::mesh() const {
  if (!impl_->settings.keep_mesh) {
    throw std::logic_error("StreamingMeasurer::mesh: MeasureSettings::keep_mesh is off");
  }
  if (!impl_->slices.complete()) {
    throw std::logic_error("StreamingMeasurer::mesh: stack incomplete (" + std::to_string(impl_->slices.received) +
                           "/" + std::to_string(impl_->grid.depth) + " slices)");
  }
  impl_->drain();
  return impl_->build_mesh();
}

}  // namespace pinhole::processing
