#include "measure_settings_choice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "bad_input.hpp"
#include "measure_args.hpp"
#include "pinhole/acquisition/report/channel_psf.hpp"
#include "pinhole/acquisition/report/recorded_settings.hpp"
#include "psf_estimate_option.hpp"

namespace pinhole::cli {
namespace {

template <typename T>
T parsed(std::optional<T> value, const std::string& option, const std::string& text) {
  if (!value) throw BadInput(option + " " + text + ": not a known name");
  return *value;
}

std::optional<acquisition::RecordedSettings> recorded_settings(const MeasureOptions& options,
                                                               const acquisition::StackInfo& info,
                                                               int channel,
                                                               std::vector<std::string>& warnings) {
  const auto c = static_cast<std::size_t>(channel);
  if (options.ignore_stack_settings || c >= info.recorded_measurement.size() ||
      !info.recorded_measurement[c])
    return std::nullopt;
  std::optional<acquisition::RecordedSettings> recorded;
  try {
    recorded = acquisition::parse_recorded_settings(*info.recorded_measurement[c]);
  } catch (const std::invalid_argument& e) {
    throw BadInput(fmt::format(
        "{}: channel {}: the stack's recorded {} (--no-stack-settings ignores what it records)",
        info.path.string(),
        info.channel_names[c].empty() ? std::to_string(channel) : info.channel_names[c], e.what()));
  }
  for (const std::string& key : recorded->unknown_keys)
    warnings.push_back(fmt::format(
        "the stack records measurement setting {}, which this version does not know: not applied",
        key));
  return recorded;
}

// The PSF when the command line does not give it: the stack's record, else
// its optics, else read from the data (where they cannot tell it, none).
void choose_blur(const std::optional<acquisition::RecordedSettings>& recorded,
                 const acquisition::StackInfo& info, int channel, ChosenSettings& out) {
  if (recorded && recorded->keys.contains("blur_sigma_um")) {
    out.settings.blur_sigma_um = recorded->settings.blur_sigma_um;
    out.source["blur_sigma_um"] = "stack";
    out.from_stack.push_back("blur_sigma_um");
    out.psf = {{"source", "stack"},
               {"recorded_source", recorded->blur_sigma_source.empty()
                                       ? nlohmann::json()
                                       : nlohmann::json(recorded->blur_sigma_source)}};
    return;
  }
  const auto c = static_cast<std::size_t>(channel);
  const acquisition::ChannelPsf psf = acquisition::psf_of_channel(
      c < info.optics.size() ? info.optics[c] : acquisition::ChannelOptics{});
  if (psf.sigma_um) {
    out.settings.blur_sigma_um = psf.sigma_um;
    out.source["blur_sigma_um"] = "ome-optics";
    out.psf = psf.inputs;
    out.psf["source"] = "ome-optics";
  } else {
    out.estimate_psf = true;
    out.source["blur_sigma_um"] = "estimated";
    out.psf = {{"source", "none"}, {"reason", psf.missing}};  // unless the estimate succeeds
  }
}

// Whether the setting `key` of `s` is what it would be without the stack's record.
bool same_as_default(const std::string& key, const processing::MeasureSettings& s) {
  const processing::MeasureSettings d;
  if (key == "iso") return s.iso == d.iso;
  if (key == "vertices") return s.vertices == d.vertices;
  if (key == "ambiguity") return s.ambiguity == d.ambiguity;
  if (key == "prefilter") return s.prefilter == d.prefilter;
  if (key == "gaussian_sigma_um") return s.gaussian_sigma_um == d.gaussian_sigma_um;
  if (key == "blur_sigma_um") return s.blur_sigma_um == d.blur_sigma_um;
  if (key == "axial_scale") return s.axial_scale == d.axial_scale;
  if (key == "min_object_um3") return s.min_object_um3 == kDefaultMinObjectUm3;
  if (key == "auto_iso_stride") return s.auto_iso_stride == d.auto_iso_stride;
  return false;  // the corrections (unmix_matrix, bleach_passes) are none by default
}

}  // namespace

ChosenSettings choose_measure_settings(const MeasureOptions& opt,
                                       const acquisition::StackInfo& info, int channel) {
  ChosenSettings out;
  const auto recorded = recorded_settings(opt, info, channel, out.warnings);
  processing::MeasureSettings& s = out.settings;
  // The command line's value, else the stack's, else the default `s` already holds.
  const auto take = [&](const char* key, bool given, const auto& from_command_line,
                        const auto& from_stack) {
    if (given) {
      from_command_line();
      out.source[key] = "command-line";
    } else if (recorded && recorded->keys.contains(key)) {
      from_stack(recorded->settings);
      out.source[key] = "stack";
      out.from_stack.push_back(key);
    } else {
      out.source[key] = "default";
    }
  };
  using Recorded = processing::MeasureSettings;
  take(
      "iso", opt.iso.has_value(),
      [&] {
        out.iso_levels = iso_levels(*opt.iso);
        if (!out.iso_levels.empty()) s.iso = out.iso_levels.front();
      },
      [&](const Recorded& r) {
        s.iso = r.iso;
        if (r.iso) out.iso_levels = {*r.iso};
      });
  take(
      "vertices", opt.vertices.has_value(),
      [&] {
        s.vertices =
            parsed(processing::parse_vertex_mode(*opt.vertices), "--vertices", *opt.vertices);
      },
      [&](const Recorded& r) { s.vertices = r.vertices; });
  take(
      "ambiguity", opt.ambiguity.has_value(),
      [&] {
        s.ambiguity =
            parsed(processing::parse_ambiguity_mode(*opt.ambiguity), "--ambiguity", *opt.ambiguity);
      },
      [&](const Recorded& r) { s.ambiguity = r.ambiguity; });
  take(
      "prefilter", opt.prefilter.has_value(),
      [&] {
        s.prefilter =
            parsed(processing::parse_prefilter(*opt.prefilter), "--prefilter", *opt.prefilter);
      },
      [&](const Recorded& r) { s.prefilter = r.prefilter; });
  take(
      "gaussian_sigma_um", opt.gaussian_sigma_um.has_value(),
      [&] {
        s.gaussian_sigma_um = parse_triple(*opt.gaussian_sigma_um, "--gaussian-sigma-um", false);
      },
      [&](const Recorded& r) { s.gaussian_sigma_um = r.gaussian_sigma_um; });
  if (opt.blur_sigma_um == "estimate") {
    out.estimate_psf = out.estimate_required = true;
    out.source["blur_sigma_um"] = "command-line";
    out.psf = {{"source", "estimated"}};
  } else if (opt.blur_sigma_um) {
    if (*opt.blur_sigma_um != "none")
      s.blur_sigma_um = parse_triple(*opt.blur_sigma_um, "--blur-sigma-um", true);
    out.source["blur_sigma_um"] = "command-line";
    out.psf = {{"source", "command-line"}};
  } else {
    choose_blur(recorded, info, channel, out);
  }
  out.psf["sigma_um"] = s.blur_sigma_um ? nlohmann::json(*s.blur_sigma_um) : nlohmann::json();
  take(
      "axial_scale", opt.axial_scale.has_value(), [&] { s.axial_scale = *opt.axial_scale; },
      [&](const Recorded& r) { s.axial_scale = r.axial_scale; });
  s.min_object_um3 = kDefaultMinObjectUm3;  // the CLI's default, not the library's 0
  take(
      "min_object_um3", opt.min_object_um3.has_value(),
      [&] { s.min_object_um3 = *opt.min_object_um3; },
      [&](const Recorded& r) { s.min_object_um3 = r.min_object_um3; });
  take(
      "auto_iso_stride", opt.auto_iso_stride.has_value(),
      [&] { s.auto_iso_stride = *opt.auto_iso_stride; },
      [&](const Recorded& r) { s.auto_iso_stride = r.auto_iso_stride; });
  if (opt.unmix) {
    out.unmix = *opt.unmix;
  } else if (recorded && !recorded->unmix_matrix.empty()) {
    out.unmix = recorded->unmix_matrix;
    out.from_stack.push_back("unmix_matrix");
  }
  if (opt.bleach_passes) {
    out.bleach_passes = *opt.bleach_passes;
  } else if (recorded && recorded->bleach_passes > 0) {
    out.bleach_passes = recorded->bleach_passes;
    out.from_stack.push_back("bleach_passes");
  }
  // Never from the stack: the numbers do not depend on it, and the machine is not the scan's.
  if (opt.threads) s.threads = *opt.threads;
  out.source["threads"] = opt.threads ? "command-line" : "default";
  for (const std::string& key : out.from_stack)
    if (!same_as_default(key, s)) out.from_stack_not_default.push_back(key);
  return out;
}

void use_psf_estimate(ChosenSettings& chosen, const processing::PsfEstimate& estimate) {
  if (!estimate.estimable) {
    chosen.psf["reason"] = chosen.psf.value("reason", "") + "; not estimable from the data: " + estimate.reason;
    chosen.source["blur_sigma_um"] = "default";
    return;
  }
  chosen.settings.blur_sigma_um = estimate.blur_sigma_um();
  chosen.psf = psf_json(estimate);
  chosen.psf["source"] = "estimated";
  chosen.psf["description"] = describe_psf(estimate);
  chosen.psf["sigma_um"] = *chosen.settings.blur_sigma_um;
}

std::string describe_psf(const ChosenSettings& chosen) {
  const nlohmann::json& psf = chosen.psf;
  const std::string source = psf.value("source", "");
  if (!chosen.settings.blur_sigma_um) {
    if (source == "command-line") return "no blur correction (--blur-sigma-um none)";
    if (source == "stack") return "no blur correction, as the stack records for the scan";
    return fmt::format("no blur correction: {} (--blur-sigma-um X,Y,Z gives the PSF)",
                       psf.value("reason", ""));
  }
  const auto& b = *chosen.settings.blur_sigma_um;
  std::string text =
      fmt::format("blur correction: sigma {:.4g}, {:.4g}, {:.4g} um ", b[0], b[1], b[2]);
  if (source == "command-line") return text + "(--blur-sigma-um)";
  if (source == "estimated") return text + "estimated from the data: " + psf.value("description", "");
  if (source == "stack") {
    const auto& from = psf["recorded_source"];
    return text + "as the stack records for the scan" +
           (from.is_string() ? " (" + from.get<std::string>() + ")" : "");
  }
  text += fmt::format("from the stack's optics, {}: NA {}, n {}, emission {} nm",
                      psf["model"].get<std::string>(), psf["na"].get<double>(),
                      psf["refractive_index"].get<double>(), psf["emission_nm"].get<double>());
  if (psf.contains("excitation_nm"))
    text += fmt::format(", excitation {} nm, pinhole {:.3g} AU", psf["excitation_nm"].get<double>(),
                        psf["pinhole_au"].get<double>());
  for (const auto& a : psf["assumed"]) text += "; assumed " + a.get<std::string>();
  return text;
}

}  // namespace pinhole::cli
