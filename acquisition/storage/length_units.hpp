#pragma once
// Length unit names as OME-XML, ImageJ and tifffile spell them, to µm.

#include <optional>
#include <string_view>

namespace pinhole::acquisition::detail {

// µm per one UNIT, or nullopt for names that are not a physical length
// ("pixel", "reference frame", "", unknown). Accepts the OME UnitsLength
// symbols (µm with U+00B5 or U+03BC, nm, mm, cm, m, Å, pm, in ...), "um",
// "micron"/"microns", and the literal "\u00B5m" that ImageJ writes and
// tifffile passes through unescaped.
std::optional<double> micrometres_per(std::string_view unit);

}  // namespace pinhole::acquisition::detail
