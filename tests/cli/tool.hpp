#pragma once
// Runs the built qrl-stiffness (QRL_BINARY_DIR "/qrl-stiffness", or another program given) as a
// user would, for the tests in tests/cli/: fork + execv with the arguments given (no shell), optional environment changes and
// working directory, stdout and stderr captured to files, a wall-clock limit. Also a temporary
// folder that removes itself, and small file helpers.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace qrl_cli_test {

inline const std::string kTool = QRL_BINARY_DIR "/qrl-stiffness";
// The built tool of that name, e.g. tool_path("qrl-sweep") (tests/CMakeLists.txt builds it first).
inline std::string tool_path(const std::string& name) { return QRL_BINARY_DIR "/" + name; }

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void spit(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// The names in a folder (not recursive).
inline std::set<std::string> names_in(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    names.insert(entry.path().filename().string());
  return names;
}

// A fresh folder under the system's temporary folder, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "qrl-cli-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct Environment {
  std::vector<std::pair<std::string, std::string>> set;  // name, value
  std::vector<std::string> unset;
  rlim_t address_space_limit = RLIM_INFINITY;  // RLIMIT_AS of the tool (ulimit -v), in bytes
};

struct Outcome {
  bool exited = false;     // ended by exit() / return from main
  int exit_code = -1;      // when exited
  int signal = 0;          // when killed by a signal
  bool timed_out = false;  // killed by us after the limit
  double cpu_seconds = 0;  // user + system time of the tool
  std::string out, err;
  std::string describe() const {
    std::string s = exited ? "exit code " + std::to_string(exit_code)
                           : "signal " + std::to_string(signal);
    if (timed_out) s += " (timed out)";
    return s + "\n--- stdout ---\n" + out + "\n--- stderr ---\n" + err;
  }
};

// A running qrl-stiffness; its output goes to files in a private folder.
class Process {
 public:
  Process(const std::vector<std::string>& args, const std::string& cwd = "",
          const Environment& env = {}, const std::string& program = kTool)
      : capture_() {
    out_path_ = capture_ / "stdout";
    err_path_ = capture_ / "stderr";
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int out = ::open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out < 0 || err < 0) ::_exit(125);
      ::dup2(out, 1);
      ::dup2(err, 2);
      const int null = ::open("/dev/null", O_RDONLY);
      if (null >= 0) ::dup2(null, 0);
      for (const auto& [name, value] : env.set) ::setenv(name.c_str(), value.c_str(), 1);
      for (const auto& name : env.unset) ::unsetenv(name.c_str());
      if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
      if (env.address_space_limit != RLIM_INFINITY) {
        const rlimit limit{env.address_space_limit, env.address_space_limit};
        if (::setrlimit(RLIMIT_AS, &limit) != 0) ::_exit(124);
      }
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(program.c_str()));
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(program.c_str(), argv.data());
      ::_exit(127);
    }
  }
  ~Process() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  std::string stderr_so_far() const { return slurp(err_path_); }

  // Waits until stderr contains `text`; false if the process ended or `limit` passed first.
  bool wait_for_stderr(const std::string& text, std::chrono::duration<double> limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      if (stderr_so_far().find(text) != std::string::npos) return true;
      if (ended()) return stderr_so_far().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  void send(int signal) { ::kill(pid_, signal); }
  pid_t pid() const { return pid_; }

  // Waits for the end (killing it after `limit`) and returns what happened.
  Outcome wait(std::chrono::duration<double> limit = std::chrono::seconds(300)) {
    Outcome o;
    const auto end = std::chrono::steady_clock::now() + limit;
    while (!reaped_) {
      if (!ended()) {
        if (std::chrono::steady_clock::now() > end) {
          ::kill(pid_, SIGKILL);
          o.timed_out = true;
          int status = 0;
          ::wait4(pid_, &status, 0, &usage_);
          status_ = status;
          reaped_ = true;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    o.exited = WIFEXITED(status_);
    if (o.exited) o.exit_code = WEXITSTATUS(status_);
    if (WIFSIGNALED(status_)) o.signal = WTERMSIG(status_);
    o.cpu_seconds = static_cast<double>(usage_.ru_utime.tv_sec + usage_.ru_stime.tv_sec) +
                    1e-6 * static_cast<double>(usage_.ru_utime.tv_usec + usage_.ru_stime.tv_usec);
    o.out = slurp(out_path_);
    o.err = slurp(err_path_);
    return o;
  }

 private:
  bool ended() {
    if (reaped_) return true;
    int status = 0;
    const pid_t r = ::wait4(pid_, &status, WNOHANG, &usage_);
    if (r == pid_) {
      status_ = status;
      reaped_ = true;
    }
    return reaped_;
  }

  TempDir capture_;
  std::filesystem::path out_path_, err_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
  rusage usage_{};
};

inline Outcome run_tool(const std::vector<std::string>& args, const std::string& cwd = "",
                        const Environment& env = {},
                        std::chrono::duration<double> limit = std::chrono::seconds(300),
                        const std::string& program = kTool) {
  Process p(args, cwd, env, program);
  return p.wait(limit);
}

}  // namespace qrl_cli_test
