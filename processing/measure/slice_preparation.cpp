#include "measure/slice_preparation.hpp"

namespace pinhole::processing::mc {

void prepare_slice(const SliceSamples& samples, double iso, AmbiguityMode ambiguity, bool find_range,
                   PreparedSlice& p, SliceMask& mask) {
  p.samples = samples;
  p.range.reset();
  if (find_range) {
    std::pair<unsigned, unsigned> range;
    mask.classify(p.samples, iso, &range);
    p.range = range;
  } else {
    mask.classify(p.samples, iso);
  }
  p.mask = &mask;
  label_slice(mask, p.samples, iso, ambiguity, p.labels);
}

std::unique_ptr<PreparedSlice> prepare_virtual_slice(const SliceSamples& padding, int padded_width,
                                                     int padded_height, double iso, AmbiguityMode ambiguity) {
  auto p = std::make_unique<PreparedSlice>();
  p->samples = padding;
  p->in.clear(padded_width, padded_height);
  label_slice(p->in, p->samples, iso, ambiguity, p->labels);
  return p;
}

std::unique_ptr<PreparedSlice> PreparedSliceBuffers::take() {
  if (spare_.empty()) return std::make_unique<PreparedSlice>();
  std::unique_ptr<PreparedSlice> p = std::move(spare_.back());
  spare_.pop_back();
  return p;
}

void PreparedSliceBuffers::give_back(std::unique_ptr<PreparedSlice> p, bool parallel) {
  if (!p) return;
  if (parallel && reserve_) {
    const std::size_t bytes = p->storage_bytes();
    const int home = p->home;  // (read before p is moved into the call)
    reserve_->keep(home, std::move(p), bytes);
  } else if (spare_.size() < kept_) {
    spare_.push_back(std::move(p));
  }
}

}  // namespace pinhole::processing::mc
