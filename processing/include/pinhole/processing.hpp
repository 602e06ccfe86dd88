#pragma once
// The processing library's whole public API in one include, for programs that
// embed the measurer (examples/measure_stack.cpp; find_package(pinhole) gives
// the target pinhole::processing, pkg-config the module pinhole-processing).
// The report's segmentation methods (local_operator.hpp,
// ellipse_fit_measurer.hpp) are a library of their own on OpenCV, not in it.

#include "pinhole/processing/binary_area.hpp"
#include "pinhole/processing/bleach_normalisation.hpp"
#include "pinhole/processing/bleed_through_fit.hpp"
#include "pinhole/processing/channel_stack.hpp"
#include "pinhole/processing/dividing_cubes.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/heap_policy.hpp"
#include "pinhole/processing/iso_series.hpp"
#include "pinhole/processing/mask_surface.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/measure_workers.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/prefilter.hpp"
#include "pinhole/processing/psf_estimate.hpp"
#include "pinhole/processing/slice.hpp"
#include "pinhole/processing/slice_store.hpp"
#include "pinhole/processing/spectral_unmixing.hpp"
#include "pinhole/processing/streaming_measurer.hpp"
#include "pinhole/processing/surface_mesh.hpp"
