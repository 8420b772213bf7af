#include "app/bench_targets.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>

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

// What the JSON of the run says: the error estimate (qrl-stiffness) or the answer (qrl-calibrate).
void read_json(const std::string& text, BenchTargetRow& row) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    row.failure = "its JSON output could not be read";
    return;
  }
  if (j.contains("realizations") && j["realizations"].is_array())
    for (const auto& r : j["realizations"])
      row.error_estimate = std::max(row.error_estimate, r["diagnostics"]["error_estimate"].get<double>());
  if (j.contains("calibration")) {
    const auto& c = j["calibration"];
    row.answer = "lmin " + shortest_text(j["lmin"].get<double>()) + ", cphi0 " +
                 shortest_text(j["cphi0"].get<double>()) + ", nu " +
                 fixed(c["achieved"]["nu"]["mean"].get<double>(), 5);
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
                  (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? " (cannot run " + program + ")" : "") + ": " + tail;
  } else {
    read_json(file_contents(json), row);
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
  const std::string what = r.answer.empty() ? fmt::format("{:.1e}", r.error_estimate) : r.answer;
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
