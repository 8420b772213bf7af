#include "qrl_bench/bench_targets.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "app/atomic_file.hpp"
#include "app/child_process.hpp"
#include "common/text.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// The environment for the child: this process's, without the tunable app/process_startup.hpp
// adds (qrl's tools add it again themselves; an earlier build then runs without it, as from a
// shell).
std::vector<std::string> child_environment() {
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e)
    if (std::strcmp(*e, "GLIBC_TUNABLES=glibc.malloc.hugetlb=1") != 0) env.emplace_back(*e);
  return env;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A problem of a tool's JSON output, naming the file and the key: the row fails with it.
struct JsonProblem : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A tool's JSON output as the rows read it. An earlier build's may lack a key or hold null there
// (milestone 1 wrote no error estimate): such a value is missing, NaN, and the table shows "–";
// anything else that is not what the row expects is a JsonProblem naming the file and the key.
class ToolJson {
 public:
  ToolJson(const std::string& text, std::string file)
      : root_(nlohmann::json::parse(text, nullptr, false)), file_(std::move(file)) {
    if (root_.is_discarded()) throw JsonProblem(file_ + ": not valid JSON");
  }

  // The value at `pointer` (RFC 6901, as "/realizations/0/diagnostics/error_estimate"); nullptr
  // when a key on the way is missing or its value null.
  const nlohmann::json* find(const std::string& pointer) const {
    const nlohmann::json* at = &root_;
    for (std::size_t start = 1; start <= pointer.size();) {
      const std::size_t end = std::min(pointer.find('/', start), pointer.size());
      const std::string key = pointer.substr(start, end - start);
      if (at->is_object()) {
        const auto it = at->find(key);
        if (it == at->end()) return nullptr;
        at = &*it;
      } else if (at->is_array() && !key.empty() && key.find_first_not_of("0123456789") == std::string::npos) {
        const std::size_t index = std::stoul(key);
        if (index >= at->size()) return nullptr;
        at = &(*at)[index];
      } else {
        refuse(pointer.substr(0, start - 1), *at, "an object with the key " + key);
      }
      if (at->is_null()) return nullptr;
      start = end + 1;
    }
    return at;
  }

  double number(const std::string& pointer) const {
    const nlohmann::json* value = find(pointer);
    if (value == nullptr) return kNaN;
    if (!value->is_number()) refuse(pointer, *value, "a number");
    return value->get<double>();
  }

  // The length of the array at `pointer`; 0 when it is missing or null.
  std::size_t array_size(const std::string& pointer) const {
    const nlohmann::json* value = find(pointer);
    if (value == nullptr) return 0;
    if (!value->is_array()) refuse(pointer, *value, "an array");
    return value->size();
  }

 private:
  [[noreturn]] void refuse(const std::string& pointer, const nlohmann::json& value,
                           const std::string& expected) const {
    throw JsonProblem(file_ + ": the key " + (pointer.empty() ? "/" : pointer) + " holds " + value.type_name() +
                      ", expected " + expected);
  }

  nlohmann::json root_;
  std::string file_;
};

// `text` (v's), or "–" when v is missing (NaN).
std::string or_dash(double v, const std::string& text) { return std::isnan(v) ? std::string("–") : text; }

// What the JSON of the run says: the error estimate (qrl-stiffness: the largest of the
// realizations', missing when one of them lacks it) or the answer (qrl-calibrate).
void read_json(const std::string& text, const std::string& file, BenchTargetRow& row) {
  try {
    const ToolJson j(text, file);
    if (row.target.tool == "qrl-calibrate") {
      const double lmin = j.number("/lmin"), cphi0 = j.number("/cphi0");
      const double nu = j.number("/calibration/achieved/nu/mean");
      row.answer = "lmin " + or_dash(lmin, shortest_text(lmin)) + ", cphi0 " + or_dash(cphi0, shortest_text(cphi0)) +
                   ", nu " + or_dash(nu, fixed(nu, 5));
      return;
    }
    if (row.target.tool == "qrl-fracture") {
      const double strength = j.number("/strength");
      double breaks = j.number("/breaks");  // an earlier build's JSON has only breaks_to_failure
      if (std::isnan(breaks)) breaks = j.number("/breaks_to_failure");
      row.error_estimate = j.number("/certificate/max_load_error");
      row.answer = "strength " + or_dash(strength, shortest_text(strength)) + ", " +
                   or_dash(breaks, shortest_text(breaks)) + " breaks, error " +
                   or_dash(row.error_estimate, fmt::format("{:.1e}", row.error_estimate));
      return;
    }
    if (row.target.tool == "qrl-strength") {
      const double cv = j.number("/spread/cv_of_means"), ratio = j.number("/spread/max_over_min_of_means");
      row.answer = "CV of the means " + or_dash(cv, fixed(100 * cv, 2)) + " %, max/min " + or_dash(ratio, fixed(ratio, 3));
      return;
    }
    const std::size_t realizations = j.array_size("/realizations");
    double largest = realizations == 0 ? kNaN : 0.0;
    for (std::size_t r = 0; r < realizations; ++r) {
      const double estimate = j.number("/realizations/" + std::to_string(r) + "/diagnostics/error_estimate");
      largest = std::isnan(largest) || std::isnan(estimate) ? kNaN : std::max(largest, estimate);
    }
    row.error_estimate = largest;
  } catch (const JsonProblem& e) {
    row.failure = e.what();
  }
}

}  // namespace

std::vector<BenchTarget> performance_targets(int max_cells) {
  const std::vector<std::string> one = {"--realizations", "1"};
  auto with = [](std::vector<std::string> a, std::initializer_list<std::string> more) {
    a.insert(a.end(), more);
    return a;
  };
  const std::vector<BenchTarget> all = {
      {"N = 20, 1 realization, 2 threads", "qrl-stiffness", with(one, {"--cells", "20", "--threads", "2"}), 20, 0.5, 0},
      {"N = 20, 1 realization, 1 thread", "qrl-stiffness", with(one, {"--cells", "20", "--threads", "1"}), 20, 0, 0},
      {"default run (N = 20, 10 realizations)", "qrl-stiffness", {"--cells", "20", "--realizations", "10"}, 20, 3, 0},
      {"qrl-calibrate --nu 0.3 (N = 20, 10 realizations)", "qrl-calibrate", {"--nu", "0.3"}, 20, 15, 0},
      {"N = 40, 1 realization", "qrl-stiffness", with(one, {"--cells", "40"}), 40, 6, 0},
      {"N = 60, 1 realization", "qrl-stiffness", with(one, {"--cells", "60"}), 60, 45, 3072},
      {"N = 80, 1 realization", "qrl-stiffness", with(one, {"--cells", "80"}), 80, 0, 16384},
  };
  std::vector<BenchTarget> kept;
  for (const auto& t : all)
    if (t.cells <= max_cells) kept.push_back(t);
  return kept;
}

std::vector<BenchTarget> fracture_targets(int max_cells) {
  const std::vector<BenchTarget> all = {
      {"N = 10 to failure, one direction", "qrl-fracture", {"--cells", "10"}, 10, 30, 0},
      {"N = 10 to the peak, one direction", "qrl-fracture", {"--cells", "10", "--stop-at", "peak"}, 10, 0, 0},
      {"N = 10 study, 20 directions x 5 realizations, peak", "qrl-strength",
       {"--cells", "10", "--realizations", "5", "--random-directions", "7", "--stop-at", "peak"}, 10, 1200, 0},
      {"N = 20 to the peak, one direction", "qrl-fracture", {"--cells", "20", "--stop-at", "peak"}, 20, 600, 8192},
      {"N = 20 to failure, one direction", "qrl-fracture", {"--cells", "20"}, 20, 0, 0},
  };
  std::vector<BenchTarget> kept;
  for (const auto& t : all)
    if (t.cells <= max_cells) kept.push_back(t);
  return kept;
}

namespace {

BenchTargetRow run_once(const BenchTarget& target, const std::string& tool_dir, const std::string& build) {
  BenchTargetRow row;
  row.target = target;
  row.build = build;
  char folder_template[] = "/tmp/qrl-bench-XXXXXX";
  const char* folder = ::mkdtemp(folder_template);
  if (folder == nullptr) throw Error(std::string("cannot create a temporary folder: ") + std::strerror(errno));
  const std::string json = std::string(folder) + "/out.json", log = std::string(folder) + "/stderr.txt";
  const std::string program = tool_dir + "/" + target.tool;
  // Everything the child needs is ready before fork: it only makes system calls.
  std::vector<std::string> args = {program};
  args.insert(args.end(), target.args.begin(), target.args.end());
  for (const char* a : {"--json", json.c_str(), "--quiet"}) args.emplace_back(a);
  std::vector<char*> argv, envp;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env = child_environment();
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork_child();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    const int err = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (null >= 0) ::dup2(null, 0), ::dup2(null, 1);
    if (err >= 0) ::dup2(err, 2);
    ::execve(program.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  rusage usage{};
  const int status = wait_child(pid, &usage);
  row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  row.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    std::string tail = file_contents(log);
    if (tail.size() > 300) tail = "..." + tail.substr(tail.size() - 300);
    row.failure = (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                     : "signal " + std::to_string(WTERMSIG(status))) +
                  (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? " (cannot run " + program + ")" : "") + ": " +
                  escaped_lines(tail);
  } else {
    read_json(file_contents(json), program + " --json " + json, row);
  }
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
  return row;
}

}  // namespace

BenchTargetRow run_bench_target(const BenchTarget& target, const std::string& tool_dir, const std::string& build,
                                int repeats) {
  BenchTargetRow best = run_once(target, tool_dir, build);
  for (int r = 1; r < repeats && best.failure.empty() && best.wall_seconds <= kRepeatedUpTo; ++r) {
    BenchTargetRow again = run_once(target, tool_dir, build);
    if (!again.failure.empty() || again.wall_seconds < best.wall_seconds) best = again;
  }
  return best;
}

void print_bench_target_header(std::ostream& out) {
  out << fmt::format("{:<50} {:<9} {:>9} {:>9} {:>10} {:>10}  {}\n", "case", "build", "wall_s", "target_s",
                     "peak_MiB", "target_MiB", "error estimate / answer");
}

void print_bench_target_row(std::ostream& out, const BenchTargetRow& r) {
  const BenchTarget& t = r.target;
  if (!r.failure.empty()) {
    out << fmt::format("{:<50} {:<9} failed after {:.2f} s: {}\n", t.name, r.build, r.wall_seconds, r.failure);
    return;
  }
  const std::string target_s = t.target_seconds > 0 ? fmt::format("{:.2f}", t.target_seconds) : "-";
  const std::string target_mb = t.target_mb > 0 ? fmt::format("{:.0f}", t.target_mb) : "-";
  const std::string what =
      r.answer.empty() ? or_dash(r.error_estimate, fmt::format("{:.1e}", r.error_estimate)) : r.answer;
  out << fmt::format("{:<50} {:<9} {:>9.2f} {:>9} {:>10.0f} {:>10}  {}\n", t.name, r.build, r.wall_seconds, target_s,
                     r.peak_mb, target_mb, what);
}

void write_bench_target_csv(std::ostream& out, const std::vector<BenchTargetRow>& rows) {
  out << "case,build,command,wall_s,target_s,peak_mib,target_mib,error_estimate,answer,failure\n";
  for (const auto& r : rows) {
    std::string command = r.target.tool;
    for (const auto& a : r.target.args) command += " " + a;
    out << csv_field(r.target.name) << ',' << r.build << ',' << csv_field(command) << ','
        << fmt::format("{:.3f},{},{:.0f},{},{:.3e}", r.wall_seconds, r.target.target_seconds, r.peak_mb,
                       r.target.target_mb, r.error_estimate)
        << ',' << csv_field(r.answer) << ',' << csv_field(r.failure) << '\n';
  }
}

}  // namespace qrl::internal
