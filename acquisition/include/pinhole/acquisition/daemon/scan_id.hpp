#pragma once
// Scan ids: the only request-supplied text that ever names a folder in the
// state dir, so they are checked against a strict form before any lookup.

#include <string>
#include <string_view>

namespace pinhole::acquisition::daemon {

// "000042-bead-single-pass": a six-digit sequence number, then the plan name
// folded to [a-z0-9-]. At most 64 characters.
std::string make_scan_id(int sequence, std::string_view plan_name);

// True only for text make_scan_id could have produced: no '/', no '.', no '%'.
bool is_valid_scan_id(std::string_view id);

// The sequence number of a valid id.
int scan_id_sequence(std::string_view id);

}  // namespace pinhole::acquisition::daemon
