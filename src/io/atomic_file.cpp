#include "io/atomic_file.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// Temporary names registered for removal on a signal. Fixed-size, lock-free slots so a signal
// handler may read them. A slot is claimed (kClaimed) before its name is copied and published
// (kReady) after, so a handler never reads a name that is being written.
constexpr int kSlots = 16;
constexpr int kNameLength = 4096;
enum SlotState : int { kFree = 0, kClaimed = 1, kReady = 2 };
std::array<std::atomic<int>, kSlots> slot_state{};
char slot_name[kSlots][kNameLength];
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads the slot states");

int register_temporary(const std::string& name) {
  if (name.size() + 1 > static_cast<size_t>(kNameLength)) return -1;
  for (int s = 0; s < kSlots; ++s) {
    int expected = kFree;
    if (slot_state[s].compare_exchange_strong(expected, kClaimed)) {
      std::memcpy(slot_name[s], name.c_str(), name.size() + 1);
      slot_state[s].store(kReady);
      return s;
    }
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) slot_state[slot].store(kFree);
}

std::string temporary_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::random_device rd;
  return dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(rd());
}

}  // namespace

void remove_pending_temporaries() noexcept {
  for (int s = 0; s < kSlots; ++s)
    if (slot_state[s].load() == kReady) ::unlink(slot_name[s]);
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  const std::string tmp = temporary_name(path);
  const int slot = register_temporary(tmp);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw Error("cannot create '" + path + "': " + std::strerror(errno));
      write(out);
      out.flush();
      if (!out) throw Error("cannot write '" + path + "': " + std::strerror(errno));
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw Error("cannot move the finished file into '" + path + "': " + std::strerror(errno));
  } catch (...) {
    std::remove(tmp.c_str());
    unregister_temporary(slot);
    throw;
  }
  unregister_temporary(slot);
}

}  // namespace qrl::internal
