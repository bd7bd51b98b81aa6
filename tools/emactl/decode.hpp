// emactl decode: a candump capture decoded to CSV, one row per frame, DBC signal names as columns.
#pragma once

#include <iosfwd>
#include <string>

namespace ema::tools::emactl {

/// Writes the CSV of the capture at path to out: t_s, interface, id, message, error, then every DBC
/// signal (empty where the frame has no such signal). A line that is not a standard-ID candump frame is
/// a row with error "not a standard candump frame". Returns false (and says why on err) when the file
/// cannot be read.
bool decode_capture(const std::string& path, std::ostream& out, std::ostream& err);

}  // namespace ema::tools::emactl
