#pragma once
// Every file qrl writes goes to a temporary file beside the target and is renamed into place only
// when complete: a failed or interrupted run leaves the old file or none, never half of one.
#include <functional>
#include <iosfwd>
#include <string>

namespace qrl::internal {

// Calls write(stream) on a temporary file in path's folder, then renames it to path. Throws
// qrl::Error (and removes the temporary file) if the file cannot be created or written, or if
// write throws (the exception is rethrown).
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Removes temporary files this process still has open (for signal handlers: async-signal-safe).
void remove_pending_temporaries() noexcept;

}  // namespace qrl::internal
