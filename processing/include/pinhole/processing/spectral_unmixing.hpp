#pragma once
// Linear unmixing of two channels that each see a little of the other's dye.
//
// Model: after the dark level b_c of each channel is taken off, a voxel reads
//   x_c - b_c = sum_d M[c][d] * s_d          (c, d = 0, 1)
// where s_d is dye d's signal in its own channel's units, so M[d][d] = 1 and
// M[c][d] (c != d) is the bleed-through of dye d into channel c as a fraction
// of what dye d gives in its own channel. Unmixing applies the inverse of M to
// every voxel pair and puts each channel's dark level back:
//   y_c = b_c + (M^-1 (x - b))_c,  rounded, clamped to [0, max_value],
// so the data keep the look the measurer expects (the same background, the
// same range) and hold one dye per channel. Noise stays (it is not unmixed),
// so background voxels keep their spread around b_c; a clamp at 0 or at the
// maximum only happens where the data were already at the edge of the range.

#include <array>
#include <cstdint>
#include <string>

#include "pinhole/processing/channel_stack.hpp"

namespace pinhole::processing {

struct MixingMatrix {
  // m[channel][dye]: dye's signal in channel per unit of its signal in its own channel.
  std::array<std::array<double, 2>, 2> m{{{1.0, 0.0}, {0.0, 1.0}}};

  double determinant() const { return m[0][0] * m[1][1] - m[0][1] * m[1][0]; }
  // Ratio of the largest to the smallest singular value (infinite when singular).
  double condition_number() const;
};

// Matrices past this condition number are refused: unmixing would multiply
// the noise of one channel into the other by about as much.
inline constexpr double kMaxUnmixingCondition = 20.0;

// Empty when the matrix can be used; otherwise what is wrong with it, in words
// (a value not finite, a diagonal entry not 1, a negative bleed-through beyond
// rounding, singular or too ill-conditioned to invert).
std::string mixing_matrix_problem(const MixingMatrix& matrix);

// Unmixes two channels of the same grid in place (see the model above).
// std::invalid_argument when the stacks differ in shape or the matrix is refused.
void unmix_channels(ChannelStack& channel0, ChannelStack& channel1, const MixingMatrix& matrix,
                    const std::array<double, 2>& background);

}  // namespace pinhole::processing
