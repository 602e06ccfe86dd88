#pragma once
// A useq-schema MDASequence (JSON or YAML, as pymmcore-plus and Micro-Manager
// scripts write them) read as a pinhole scan plan. What useq describes maps to
// the plan's own keys:
//   z_plan {range, step} | {above, below, step}   the z grid relative to the focus
//   z_plan {top, bottom, step}                     the z grid in stage positions
//   z_plan {relative: [...]} | {absolute: [...]}   the same, evenly spaced and rising
//   channels [{config, exposure}]                  the plan's channels, in order
//   axis_order                                     'c' before 'z': stack-sequential,
//                                                  after: frame-sequential
// and what it does not describe is in metadata.pinhole: hardware, name,
// description, simulation, detector, the stack's passes / settle / backlash /
// direction, a default `measure` for every channel, and per config name the
// channel's pinhole keys (dye, laser, gain, ...; without a dye, the config
// name is the dye's). What pinhole cannot honour (stage positions, grid and time
// plans, autofocus, go_up false, do_stack false, z_offset, acquire_every,
// camera, a group other than Channel) is refused at its key.

#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition {

// A document with none of a plan's own `stack` / `scans` and any of useq's
// z_plan, axis_order or metadata.pinhole.
bool is_useq_sequence(const drivers::ConfigNode& root);

// The plan document the sequence describes (nodes from its pinhole section
// keep their positions in the file). Throws drivers::ConfigError at the key it refuses.
drivers::ConfigNode plan_of_useq_sequence(const drivers::ConfigNode& root);

}  // namespace pinhole::acquisition
