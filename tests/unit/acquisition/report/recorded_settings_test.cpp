// The measurement settings a stack records: every field that decides the
// numbers reads back to the same bits, and a record that cannot be read is
// refused naming the key and the value.
#include "pinhole/acquisition/report/recorded_settings.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <random>

namespace pinhole::acquisition {
namespace {

using processing::AmbiguityMode;
using processing::MeasureSettings;
using processing::Prefilter;
using processing::VertexMode;
using ::testing::HasSubstr;

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

void expect_same_bits(const MeasureSettings& a, const MeasureSettings& b) {
  ASSERT_EQ(a.iso.has_value(), b.iso.has_value());
  if (a.iso) {
    EXPECT_EQ(bits(*a.iso), bits(*b.iso));
  }
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.ambiguity, b.ambiguity);
  EXPECT_EQ(a.prefilter, b.prefilter);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bits(a.gaussian_sigma_um[i]), bits(b.gaussian_sigma_um[i]));
  ASSERT_EQ(a.blur_sigma_um.has_value(), b.blur_sigma_um.has_value());
  if (a.blur_sigma_um) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(bits((*a.blur_sigma_um)[i]), bits((*b.blur_sigma_um)[i]));
  }
  EXPECT_EQ(bits(a.axial_scale), bits(b.axial_scale));
  EXPECT_EQ(bits(a.min_object_um3), bits(b.min_object_um3));
  EXPECT_EQ(a.auto_iso_stride, b.auto_iso_stride);
  EXPECT_EQ(a.threads, b.threads);
}

// Settings with values no short decimal holds (the sim's PSF sigmas are such).
MeasureSettings random_settings(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto awkward = [&](double scale) { return scale * unit(rng) * (1.0 + 1e-15 * unit(rng)); };
  MeasureSettings s;
  if (rng() % 2) s.iso = awkward(255.0);
  s.vertices = rng() % 2 ? VertexMode::Exact : VertexMode::Midpoint;
  const AmbiguityMode modes[] = {AmbiguityMode::Asymptotic, AmbiguityMode::LargerVolume,
                                 AmbiguityMode::SmallerVolume};
  s.ambiguity = modes[rng() % 3];
  const Prefilter filters[] = {Prefilter::None, Prefilter::Median2D, Prefilter::Median3D,
                               Prefilter::Gaussian3D};
  s.prefilter = filters[rng() % 4];
  s.gaussian_sigma_um = {awkward(1.0) + 1e-3, awkward(1.0) + 1e-3, awkward(2.0) + 1e-3};
  if (rng() % 3)
    s.blur_sigma_um =
        std::array<double, 3>{awkward(0.3), awkward(0.3), rng() % 5 ? awkward(1.0) : 0.0};
  s.axial_scale = 0.5 + awkward(1.0);
  s.min_object_um3 = rng() % 4 ? awkward(1e4) : 0.0;
  s.auto_iso_stride = 1 + static_cast<int>(rng() % 5);
  s.threads = 1 + static_cast<int>(rng() % 64);
  return s;
}

TEST(RecordedSettings, EveryFieldReadsBackToTheSameBits) {
  std::mt19937_64 rng(1998);
  for (int i = 0; i < 500; ++i) {
    const MeasureSettings s = random_settings(rng);
    const RecordedSettings r =
        parse_recorded_settings(recorded_settings_pairs(s, "instrument-psf"));
    expect_same_bits(s, r.settings);
    EXPECT_EQ(r.blur_sigma_source, "instrument-psf");
    EXPECT_EQ(r.keys.size(), kRecordedSettingKeys.size());
    EXPECT_TRUE(r.unknown_keys.empty());
  }
}

// A chondron plan's corrected channels also record their corrections.
TEST(RecordedSettings, CorrectionsReadBack) {
  KeyValues pairs = recorded_settings_pairs(MeasureSettings{}, "plan");
  pairs.insert(pairs.end() - 1, {{"unmix_matrix", "/lab/argon.yaml"}, {"bleach_passes", "2"}});
  const RecordedSettings r = parse_recorded_settings(pairs);
  EXPECT_EQ(r.unmix_matrix, "/lab/argon.yaml");
  EXPECT_EQ(r.bleach_passes, 2);
  EXPECT_TRUE(r.unknown_keys.empty());
  EXPECT_EQ(r.keys.size(), kRecordedSettingKeys.size() + kRecordedCorrectionKeys.size());
  EXPECT_THROW(parse_recorded_settings({{"bleach_passes", "1"}}), std::invalid_argument);
  EXPECT_THROW(parse_recorded_settings({{"unmix_matrix", ""}}), std::invalid_argument);
}

TEST(RecordedSettings, WrittenInTheDocumentedForm) {
  MeasureSettings s;
  s.blur_sigma_um = std::array<double, 3>{0.1, 0.1, 0.3};
  s.min_object_um3 = 10;
  s.auto_iso_stride = 2;
  const KeyValues pairs = recorded_settings_pairs(s, "plan");
  const KeyValues expected = {{"iso", "auto"},
                              {"auto_iso_stride", "2"},
                              {"vertices", "exact"},
                              {"ambiguity", "asymptotic"},
                              {"prefilter", "gaussian-3d"},
                              {"gaussian_sigma_um", "0.25,0.25,0.25"},
                              {"blur_sigma_um", "0.1,0.1,0.3"},
                              {"blur_sigma_source", "plan"},
                              {"axial_scale", "1"},
                              {"min_object_um3", "10"},
                              {"threads", "1"}};
  EXPECT_EQ(pairs, expected);
  s.blur_sigma_um.reset();
  s.iso = 131.5;
  const KeyValues second = recorded_settings_pairs(s, "none");
  EXPECT_EQ(second[0], (std::pair<std::string, std::string>{"iso", "131.5"}));
  EXPECT_EQ(second[6], (std::pair<std::string, std::string>{"blur_sigma_um", "none"}));
}

TEST(RecordedSettings, APartialRecordSetsOnlyItsKeys) {
  const RecordedSettings r =
      parse_recorded_settings({{"min_object_um3", "10"}, {"blur_sigma_um", "0,0,0.5"}});
  EXPECT_EQ(r.keys, (std::set<std::string, std::less<>>{"blur_sigma_um", "min_object_um3"}));
  EXPECT_EQ(r.settings.min_object_um3, 10.0);
  EXPECT_EQ(r.settings.blur_sigma_um, (std::array<double, 3>{0, 0, 0.5}));
  const MeasureSettings defaults;
  EXPECT_EQ(r.settings.auto_iso_stride, defaults.auto_iso_stride);
  EXPECT_EQ(r.settings.prefilter, defaults.prefilter);
  EXPECT_EQ(r.blur_sigma_source, "");
}

TEST(RecordedSettings, KeysOfAnotherVersionAreSetAsideNotApplied) {
  const RecordedSettings r = parse_recorded_settings({{"iso", "auto"}, {"future_knob", "7"}});
  EXPECT_EQ(r.unknown_keys, (std::vector<std::string>{"future_knob"}));
  EXPECT_EQ(r.keys.size(), 1u);
}

TEST(RecordedSettings, AValueThatCannotBeReadIsRefusedByKeyAndValue) {
  const std::pair<std::string, std::string> bad[] = {{"iso", "half"},
                                                     {"iso", "nan"},
                                                     {"iso", ""},
                                                     {"auto_iso_stride", "0"},
                                                     {"auto_iso_stride", "2.5"},
                                                     {"vertices", "nearest"},
                                                     {"ambiguity", "largest"},
                                                     {"prefilter", "gaussian"},
                                                     {"gaussian_sigma_um", "0.25,0.25"},
                                                     {"gaussian_sigma_um", "0,0.25,0.25"},
                                                     {"gaussian_sigma_um", "0.25,0.25,0.25,1"},
                                                     {"blur_sigma_um", "-0.1,0.1,0.3"},
                                                     {"blur_sigma_um", "0.1;0.1;0.3"},
                                                     {"blur_sigma_um", "inf,0.1,0.3"},
                                                     {"axial_scale", "0"},
                                                     {"axial_scale", "1 "},
                                                     {"min_object_um3", "-1"},
                                                     {"min_object_um3", "ten"},
                                                     {"threads", "65"},
                                                     {"threads", "x"}};
  for (const auto& entry : bad) {
    const auto& [key, value] = entry;
    EXPECT_THAT([&entry] { parse_recorded_settings({entry}); },
                testing::ThrowsMessage<std::invalid_argument>(
                    HasSubstr("measurement setting " + key + "=\"" + value + "\": expected")))
        << key << "=" << value;
  }
}

TEST(RecordedSettings, AKeyGivenTwiceIsRefused) {
  EXPECT_THAT(
      [] {
        parse_recorded_settings({{"min_object_um3", "10"}, {"min_object_um3", "10"}});
      },
      testing::ThrowsMessage<std::invalid_argument>(HasSubstr("min_object_um3 is given twice")));
}

}  // namespace
}  // namespace pinhole::acquisition
