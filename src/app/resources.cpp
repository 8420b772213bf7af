#include "app/resources.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>

#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A cgroup (v2, then v1) memory limit, +inf if none.
double cgroup_limit() {
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(path);
    double bytes = 0;
    if (in >> bytes && bytes > 0) return bytes;
  }
  return kInfinity;
}

std::string amount(double bytes) {
  char buf[32];
  if (bytes >= 1e12)
    std::snprintf(buf, sizeof buf, "%.3g TB", bytes / 1e12);
  else if (bytes >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  else
    std::snprintf(buf, sizeof buf, "%.0f MB", std::max(1.0, bytes / 1e6));
  return buf;
}

std::string count(double n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, n < 1e7 ? "%.0f" : "%.3g", n);
  return buf;
}

}  // namespace

MemoryAvailable memory_available() {
  MemoryAvailable a;
  const double physical =
      static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  const double cgroup = cgroup_limit();
  a.resident_bytes = physical > 0 ? std::min(physical, cgroup) : cgroup;
  a.resident_source = cgroup < physical ? "cgroup memory limit" : "physical memory";
  rlimit limit{};
  a.address_space_bytes = ::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY
                              ? static_cast<double>(limit.rlim_cur)
                              : kInfinity;
  return a;
}

void require_memory(const MemoryCase& c, const std::string& what) {
  const std::string size = what + " (" + count(c.particles) + " particles, ~" + count(c.bonds) +
                           " bonds" + (c.angles > 0 ? ", ~" + count(c.angles) + " angle springs" : "") +
                           (c.concurrent > 1 ? ", " + std::to_string(c.concurrent) + " realizations at once" : "") +
                           ")";
  if (c.method == StiffnessMethod::static_response && (c.particles > INT_MAX / 3 || c.particles + 2 * c.bonds > INT_MAX))
    throw InvalidInput(size + " has ~" + count(c.particles + 2 * c.bonds) +
                       " Hessian blocks: more than the 2^31 - 1 its int indices allow (lower "
                       "--cells or --acut)");
  const MemoryEstimate e = estimate_memory(c);
  const MemoryAvailable a = memory_available();
  if (e.resident_bytes > a.resident_bytes)
    throw InvalidInput(size + " needs ~" + amount(e.resident_bytes) + " of memory (" + e.route +
                       "), " + amount(a.resident_bytes) + " available (" + a.resident_source +
                       "): lower --cells" + (c.concurrent > 1 ? " or --threads" : ""));
  if (e.address_space_bytes > a.address_space_bytes)
    throw InvalidInput(size + " needs ~" + amount(e.address_space_bytes) + " of address space (" +
                       e.route + ", with thread stacks and BLAS buffers), " +
                       amount(a.address_space_bytes) +
                       " available (the address-space limit, ulimit -v): raise the limit or lower --cells" +
                       (c.threads > 1 ? " or --threads" : ""));
}

std::string out_of_memory_message(const std::exception& e) {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  const MemoryAvailable a = memory_available();
  std::string message = std::string("out of memory (") + e.what() + "; peak resident " +
                        amount(1024.0 * static_cast<double>(usage.ru_maxrss)) + ", " +
                        amount(a.resident_bytes) + " " + a.resident_source;
  if (a.address_space_bytes < kInfinity)
    message += ", address-space limit (ulimit -v) " + amount(a.address_space_bytes);
  return message + ")";
}

}  // namespace qrl::internal
