#pragma once

#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::processing::mc {

// Decision for one ambiguous face: in-corners p, q on one diagonal, out-corners
// r, s on the other (p, q >= iso > r, s). Returns true when the in-corners are
// joined across the face.
//
// Asymptotic decider (Nielson & Hamann 1991): the bilinear interpolant over the
// face has a saddle of value (pq - rs) / (p + q - r - s); the in-corners are
// joined iff the saddle is >= iso (the same ">= iso is in" rule as the
// corners). The denominator is > 0 on every ambiguous face (p + q >= 2 iso >
// r + s), and the test is evaluated without division as
// (p - iso)(q - iso) >= (r - iso)(s - iso), which is symmetric in p, q and in
// r, s: every cube sharing the face computes the same bits.
inline bool join_in_corners(double p, double q, double r, double s, double iso,
                            AmbiguityMode mode) {
  switch (mode) {
    case AmbiguityMode::LargerVolume:
      return true;
    case AmbiguityMode::SmallerVolume:
      return false;
    case AmbiguityMode::Asymptotic:
      break;
  }
  return (p - iso) * (q - iso) >= (r - iso) * (s - iso);
}

}  // namespace pinhole::processing::mc
