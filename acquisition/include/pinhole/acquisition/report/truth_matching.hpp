#pragma once
// Which ground-truth compartment a measured object is.
//
// Nearest centroid cannot tell concentric compartments apart: a layered bead's
// shells and core, a chondron's cell and capsule all share one centre. What
// does tell them apart is what the measurer sees of each: a shell is an object
// with a cavity, its material volume the compartment's volume and its enclosed
// volume everything inside its outer surface. So an object is matched, among
// the compartments of its channel's dye whose centre lies inside the object,
// to the one whose material and enclosed volumes agree best with its own; each
// compartment goes to at most one object per channel, and an object left
// without one says why.

#include <array>
#include <string>
#include <vector>

#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/drivers/instrument_knowledge.hpp"

namespace pinhole::acquisition {

// A truth record with the geometry of its outer surface, which the record
// itself does not carry for shells. The nesting follows the simulator's
// compartment names (sim/README.md): layer-k lies around layers 1..k-1, the
// capsule around the cell; any other compartment is solid.
struct TruthShape {
  drivers::GroundTruth record;
  double enclosed_volume_um3 = 0.0;  // inside its outer surface (cavities filled)
  double outer_area_um2 = 0.0;       // its outer surface alone
  bool shell = false;                // other compartments lie inside it
  std::string label() const { return record.object + "/" + record.compartment; }
};
std::vector<TruthShape> truth_shapes(const std::vector<drivers::GroundTruth>& truth);

// The simulator's truth is in the instrument's frame (full field); a stack taken
// through an ROI has its pixel (0, 0) at `origin_um` there.
std::vector<drivers::GroundTruth> in_stack_frame(std::vector<drivers::GroundTruth> truth, const std::array<double, 3>& origin_um);

struct TruthMatch {
  int object_id = 0;
  const TruthShape* truth = nullptr;  // nullptr: no compartment fits
  std::string reason;                 // why not, when unmatched
};

// One entry per object, in the objects' order. Candidates are the shapes of
// `dye` (all compartment shapes when none has it, e.g. a channel without a dye).
std::vector<TruthMatch> match_channel(const std::string& dye,
                                      const std::vector<processing::ObjectMeasurement>& objects,
                                      const std::vector<TruthShape>& shapes);

// Volumes further apart than this factor are not the same compartment.
inline constexpr double kMatchVolumeFactor = 3.0;

}  // namespace pinhole::acquisition
