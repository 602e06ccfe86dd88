#pragma once
// Named moments at which the process can be made to die as kill -9 would
// (SIGKILL sent to itself), so the kill-anywhere tests reach windows too
// short to hit from outside: between the stack's final rename and the
// removal of its partial file, between that and the report, inside the
// report's write. PINHOLE_CRASH_AT=NAME in the environment picks one;
// without it a point costs one comparison with an empty string.
//
//   partial-opened          the partial file exists, no plane in it yet
//   stack-renamed           NAME.ome.tif is in place, NAME.ome.tif.partial still there
//   partial-removed         the stack finished, the report still the "running" placeholder
//   report-before-rename    the final report written beside, not yet renamed into place
//   series-join-written     a time-lapse's joined stack synced as NAME.ome.tif.partial, not renamed
//   series-joined           a time-lapse's NAME.ome.tif in place, every point stack still there
//   point-stack-removed     the first point stack gone once the joined one was checked

namespace pinhole::acquisition {

void crash_point(const char* name);

}  // namespace pinhole::acquisition
