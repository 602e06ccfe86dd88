#include "measure/slice_intake.hpp"

#include <cmath>
#include <cstring>

#include "measure/bad_input.hpp"
#include "measure/sample_range.hpp"
#include "pinhole/processing/prefilter.hpp"
#include "runtime/prefetch_ahead.hpp"

namespace pinhole::processing::mc {

SliceIntake::SliceIntake(SliceTable& slices, const MeasureSettings& settings, std::unique_ptr<SliceStore> store)
    : slices_(slices), settings_(settings), store_(std::move(store)) {}

void SliceIntake::check(int k, double z_um, const SliceView& v) const {
  const Grid& grid = slices_.grid;
  if (k < 0 || k >= grid.depth) {
    bad_input("grid index ", k, " out of range [0, ", grid.depth, ")");
  }
  if (!std::isfinite(z_um)) bad_input("slice ", k, ": z_um is not finite (", z_um, ")");
  if (v.width != grid.width || v.height != grid.height) {
    bad_input("slice ", k, ": size ", v.width, "x", v.height, " does not match the grid ", grid.width, "x",
              grid.height);
  }
  if (v.bits != 8 && v.bits != 16) bad_input("slice ", k, ": bits must be 8 or 16 (got ", v.bits, ")");
  if (slices_.bits != 0 && v.bits != slices_.bits) {
    bad_input("slice ", k, ": ", v.bits, "-bit data in a ", slices_.bits, "-bit stack");
  }
  if (!v.data) bad_input("slice ", k, ": no pixel data");
  const std::size_t row_bytes = std::size_t(v.width) * (v.bits / 8);
  if (v.row_stride_bytes != 0 && v.row_stride_bytes < row_bytes) {
    bad_input("slice ", k, ": row stride ", v.row_stride_bytes, " < row size ", row_bytes);
  }
  if (slices_[k].present()) bad_input("slice ", k, " pushed twice");
  const double z = z_um * settings_.axial_scale;
  for (int j = k - 1; j >= 0; --j) {
    if (!slices_[j].present()) continue;
    if (!(slices_[j].z_um < z)) {
      bad_input("slice ", k, ": z ", z_um, " um is not above slice ", j, " (", slices_[j].z_um / settings_.axial_scale,
                " um); z must increase with grid index");
    }
    break;
  }
  for (int j = k + 1; j < grid.depth; ++j) {
    if (!slices_[j].present()) continue;
    if (!(slices_[j].z_um > z)) {
      bad_input("slice ", k, ": z ", z_um, " um is not below slice ", j, " (", slices_[j].z_um / settings_.axial_scale,
                " um); z must increase with grid index");
    }
    break;
  }
}

void SliceIntake::keep(int k, double z_um, const SliceView& v, std::shared_ptr<const void> owner) {
  if (slices_.bits == 0) slices_.bits = v.bits;
  const std::size_t row_bytes = std::size_t(v.width) * (v.bits / 8);
  SliceRecord& rec = slices_[k];
  if (owner && (v.row_stride_bytes == 0 || v.row_stride_bytes == row_bytes) &&
      settings_.prefilter != Prefilter::Median2D) {
    rec.owner = std::move(owner);
    rec.shared_pixels = v.data;
  } else if (slices_.bits == 8) {
    copy_in(v, rec.raw8, spare8_);
  } else {
    copy_in(v, rec.raw16, spare16_);
  }
  rec.z_um = z_um * settings_.axial_scale;
  rec.become(SliceState::Held);
  ++slices_.received;
}

template <class T>
void SliceIntake::copy_in(const SliceView& v, runtime::SliceBuffer<T>& buffer, runtime::SpareBuffers<T>& spare) {
  const std::size_t row_bytes = std::size_t(v.width) * sizeof(T);
  const std::size_t stride = v.row_stride_bytes ? v.row_stride_bytes : row_bytes;
  const auto* src = static_cast<const std::uint8_t*>(v.data);
  buffer = spare.take();
  buffer.resize(std::size_t(v.width) * v.height);
  // A packed slice in one piece, else row by row; both streamed (prefetch_ahead.hpp).
  const std::uint8_t* src_end = src + stride * std::size_t(v.height - 1) + row_bytes;
  auto* dst = reinterpret_cast<std::uint8_t*>(buffer.data());
  if (stride == row_bytes) {
    runtime::copy_prefetching(dst, src, row_bytes * std::size_t(v.height), src_end);
  } else {
    for (int y = 0; y < v.height; ++y) {
      runtime::copy_prefetching(dst + row_bytes * std::size_t(y), src + stride * y, row_bytes, src_end);
    }
  }
  if (settings_.prefilter == Prefilter::Median2D) {
    runtime::SliceBuffer<T> filtered(buffer.size());
    median_3x3(buffer.data(), filtered.data(), v.width, v.height);
    buffer.swap(filtered);
  }
}

std::pair<double, double> SliceIntake::range_of(int k) const {
  const std::size_t n = slices_.pixels();
  const SliceRecord& rec = slices_[k];
  return slices_.bits == 8 ? sample_range(rec.pixels8(), n) : sample_range(rec.pixels16(), n);
}

void SliceIntake::to_store(int k, bool keep_pixels) {
  SliceRecord& rec = slices_[k];
  const Grid& g = slices_.grid;
  // As kept: a 2-D median is not done again when it comes back.
  store_->keep(k, SliceView{g.width, g.height, slices_.bits, rec.pixels(slices_.bits), 0});
  rec.become(SliceState::Stored);
  if (!keep_pixels) drop_pixels(rec);
}

ReadSlice SliceIntake::held_samples(int k) const {
  const SliceRecord& rec = slices_[k];
  const Grid& g = slices_.grid;
  const int bits = slices_.bits;
  if (!rec.stored()) return {SliceView{g.width, g.height, bits, rec.pixels(bits), 0}, nullptr};
  const std::size_t bytes = slices_.pixels() * std::size_t(bits / 8);
  auto buffer = std::make_shared<std::vector<std::uint8_t>>(bytes);
  store_->load(k, buffer->data(), bytes);
  if (median_again()) {
    auto filtered = std::make_shared<std::vector<std::uint8_t>>(bytes);
    if (bits == 8) {
      median_3x3(buffer->data(), filtered->data(), g.width, g.height);
    } else {
      median_3x3(reinterpret_cast<const std::uint16_t*>(buffer->data()),
                 reinterpret_cast<std::uint16_t*>(filtered->data()), g.width, g.height);
    }
    buffer = std::move(filtered);
  }
  return {SliceView{g.width, g.height, bits, buffer->data(), 0}, buffer};
}

bool SliceIntake::median_again() const {
  return settings_.prefilter == Prefilter::Median2D && store_->loads_pushed_slices();
}

// Read straight into the record, unless a 2-D median comes between.
void SliceIntake::restore(int k) {
  SliceRecord& rec = slices_[k];
  const Grid& g = slices_.grid;
  const int bits = slices_.bits;
  const std::size_t n = slices_.pixels(), bytes = n * std::size_t(bits / 8);
  if (median_again()) {
    store_buffer_.resize(bytes);
    store_->load(k, store_buffer_.data(), bytes);
    const SliceView v{g.width, g.height, bits, store_buffer_.data(), 0};
    if (bits == 8) {
      copy_in(v, rec.raw8, spare8_);
    } else {
      copy_in(v, rec.raw16, spare16_);
    }
  } else if (bits == 8) {
    rec.raw8 = spare8_.take();
    rec.raw8.resize(n);
    store_->load(k, rec.raw8.data(), bytes);
  } else {
    rec.raw16 = spare16_.take();
    rec.raw16.resize(n);
    store_->load(k, rec.raw16.data(), bytes);
  }
  rec.become(SliceState::Held);
}

void SliceIntake::drop_pixels(SliceRecord& rec) {
  spare8_.give(rec.raw8);
  spare16_.give(rec.raw16);
  rec.owner.reset();
  rec.shared_pixels = nullptr;
}

}  // namespace pinhole::processing::mc
