#pragma once
// Every file qrl writes goes to a temporary file beside the target and is renamed into place only
// when complete: a failed or interrupted run leaves the old file or none, never half of one.
// What is not a regular file is never replaced by one: a symbolic link stays a link (the file it
// points to is written), a character device or FIFO (/dev/null, a named pipe) is written in place,
// a directory or anything else is refused.
// Under MPI (parallel/ranks.hpp) only rank 0 writes; on the other ranks a write does nothing.
#include <functional>
#include <iosfwd>
#include <string>

namespace qrl::internal {

// Calls write(stream) and puts the result at path: through a temporary file beside the final
// target and a rename (regular files and new ones), or directly into an existing character device
// or FIFO. Throws qrl::Error (and removes the temporary file) if the file cannot be created or
// written, naming path, the system's reason and the files this process wrote before ("already
// written: ..."), or if write throws (that exception is rethrown).
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// The whole content of the file at path ("" when it cannot be read): for reading back what a
// child process wrote.
std::string file_contents(const std::string& path);

// The file a write to path goes to: path with its symbolic links followed to the end of the chain
// (which may not exist yet). Throws qrl::Error on a loop of links.
std::string final_target(const std::string& path);

// Removes temporary files this process still has open (for signal handlers: async-signal-safe).
void remove_pending_temporaries() noexcept;

// Installs the handler every qrl tool uses for SIGINT, SIGTERM, SIGHUP and SIGPIPE: kill the child
// processes (gnuplot, benchmark workers), remove the plot folder and the pending temporaries, then
// exit with 128 + the signal (as a shell reports a death by it).
void remove_temporaries_on_signals();

}  // namespace qrl::internal
