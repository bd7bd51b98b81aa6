// Reading the position stream's key from its file ([can] position_key_file, docs/position-datagram.md
// "Key provisioning"): exactly the key's 32 raw bytes, a regular file of mode 0600 or 0400 owned by the
// running user or root. Start-up only (allocates, reads a file).
#pragma once

#include "drivers/udp/datagram_key.hpp"

#include <string>

namespace ema::drivers::udp {

/// The key in path, or an error that names the file and what is wrong with it (missing, not a regular
/// file, readable or writable by group or others, owned by another user, not exactly kKeyLen bytes). A
/// FIFO is never waited on: the file is opened non-blocking and refused from fstat().
DatagramKey::CreateResult load_key_file(const std::string& path);

}  // namespace ema::drivers::udp
