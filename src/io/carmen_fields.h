// The field layouts of CARMEN's laser messages (private to src/io), checked
// in one place for the log reader (carmen_log.cpp) and the `carmen`
// trajectory format (trajectory_file.cpp), so both accept the same lines and
// name the same errors. Defined in carmen_log.cpp.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::io::detail {

/// Reading and remission counts are whole numbers in [0, 100000].
///
/// FLASER / RLASER: `tag n r_1..r_n x y theta odom_x odom_y odom_theta
/// ipc_timestamp hostname logger_timestamp`. Sets the reading count `*n` once
/// the field count it implies is the line's; else an error after `where`
/// naming f[0] and the expected layout.
core::Status carmenFrontLaserCount(const std::vector<std::string_view>& f, const std::string& where,
                                   std::size_t* n);

/// ROBOTLASER1 / RAWLASERn: `tag`, 7 laser parameters (f[1..7]), the reading
/// count n (f[8]) and readings, the remission count r (f[9 + n]) and
/// remissions, then `tail` more fields. Sets `*n` and `*r` once the field
/// count they imply is the line's; else an error after `where` naming f[0],
/// with `params_hint` after "7 laser parameters" and `fields_hint` after
/// "expects N fields" (either may be empty) to spell the layout out.
core::Status carmenOwnGeometryCounts(const std::vector<std::string_view>& f, std::size_t tail,
                                     const std::string& where, const char* params_hint,
                                     const char* fields_hint, std::size_t* n, std::size_t* r);

}  // namespace omnimapper::io::detail
