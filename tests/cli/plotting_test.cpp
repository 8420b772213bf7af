// Text from a user or a file is data to gnuplot, never code (issue 11 §3): hostile titles given to
// qrl-sweep --title and read by qrl-convergence --from-csv (backquote command substitution, @macro,
// quotes, newlines) are drawn as text, run nothing, and the plot is still made. And a plotting tool
// ended by a signal while gnuplot runs leaves no qrl-plot-* folder and no gnuplot behind (§5).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli/tool.hpp"

namespace {

namespace fs = std::filesystem;
using qrl_cli_test::Environment;
using qrl_cli_test::names_in;
using qrl_cli_test::Process;
using qrl_cli_test::run_tool;
using qrl_cli_test::slurp;
using qrl_cli_test::spit;
using qrl_cli_test::TempDir;

const std::string kSweep = QRL_BINARY_DIR "/qrl-sweep";
const std::string kConvergence = QRL_BINARY_DIR "/qrl-convergence";
// A sweep computed earlier (the paper's Fig. 3), so that --replot computes nothing.
const std::string kSweepCsv = QRL_SOURCE_DIR "/data/fig3_eta_vs_kdev.csv";

bool gnuplot_on_path() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty() && ::access((dir + "/gnuplot").c_str(), X_OK) == 0) return true;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return false;
}

bool is_png(const std::string& path) { return slurp(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

// Hostile texts: each would run `touch <marker>` if it reached gnuplot (or a shell) as code.
std::vector<std::string> hostile_texts(const std::string& marker) {
  return {"`touch " + marker + "`",
          "@x `touch " + marker + "` @x",
          "a'b\"c `touch " + marker + "` '",
          "first line\n`touch " + marker + "`\nsystem(\"touch " + marker + "\")",
          "\"; system('touch " + marker + "'); \"",
          "trailing backslash \\"};
}

// A CSV of qrl-convergence with `title` in its header line and `method` as a method name.
std::string convergence_csv(const std::string& title, const std::string& method) {
  std::string quoted_method = "\"";
  for (char c : method) quoted_method += c == '"' ? std::string("\"\"") : std::string(1, c);
  quoted_method += "\"";
  return "# qrl-convergence: " + title + "; reference: " + title + "\n" +
         "method,setting,wall_time_s,rel_err_C11,rel_err_C12,rel_err_C44,max_rel_err,"
         "cpu_time_s,C11,C12,C44,reference,detail\n"
         "static-cholmod,reference,0.01,0,0,0,0,0.01,1,1,1,cholmod,\n" +
         quoted_method + ",tol=1e-02,0.001,1e-3,1e-3,1e-3,1e-3,0.001,1,1,1,cholmod,\n" +
         quoted_method + ",tol=1e-04,0.002,1e-6,1e-6,1e-6,1e-6,0.002,1,1,1,cholmod,\n";
}

TEST(Plotting, SweepTitleIsTextNotCode) {
  if (!gnuplot_on_path()) GTEST_SKIP() << "gnuplot is not on PATH";
  TempDir dir;
  const std::string marker = dir / "pwned";
  int n = 0;
  for (const auto& title : hostile_texts(marker)) {
    const std::string png = "plot" + std::to_string(n++) + ".png";
    const auto o = run_tool({"--replot", kSweepCsv, "--plot", png, "--title", title, "--quiet"},
                            dir.path().string(), {}, std::chrono::seconds(60), kSweep);
    EXPECT_TRUE(o.exited && o.exit_code == 0) << title << "\n" << o.describe();
    EXPECT_FALSE(fs::exists(marker)) << "ran code from the title " << title;
    EXPECT_TRUE(is_png(dir / png)) << title << "\n" << o.describe();
    fs::remove(marker);
  }
}

TEST(Plotting, ConvergenceCsvTextIsTextNotCode) {
  if (!gnuplot_on_path()) GTEST_SKIP() << "gnuplot is not on PATH";
  TempDir dir;
  const std::string marker = dir / "pwned";
  int n = 0;
  for (const auto& text : hostile_texts(marker)) {
    // A newline cannot be in a CSV line; the other texts go into the title and a method name.
    const bool one_line = text.find('\n') == std::string::npos;
    const std::string csv = "in" + std::to_string(n) + ".csv";
    const std::string png = "plot" + std::to_string(n++) + ".png";
    spit(dir / csv, convergence_csv(one_line ? text : "title", one_line ? text : "m"));
    const auto o = run_tool({"--from-csv", csv, "--png", png}, dir.path().string(), {},
                            std::chrono::seconds(60), kConvergence);
    EXPECT_TRUE(o.exited && o.exit_code == 0) << text << "\n" << o.describe();
    EXPECT_FALSE(fs::exists(marker)) << "ran code from the CSV: " << text;
    EXPECT_TRUE(is_png(dir / png)) << text << "\n" << o.describe();
    fs::remove(marker);
  }
}

// A temporary folder and an output name with quotes, spaces and backquotes: neither reaches
// gnuplot (it runs inside the folder, and the PNG is copied to the output afterwards).
TEST(Plotting, HostileFileNamesAreNotCode) {
  if (!gnuplot_on_path()) GTEST_SKIP() << "gnuplot is not on PATH";
  TempDir dir;
  const std::string marker = dir / "pwned";
  const std::string tmp = dir / ("tmp '`touch " + marker + "`\" @x");
  fs::create_directories(tmp);
  // No '/' in a file name: a relative marker, which a shell or gnuplot started in the tool's
  // folder would create there.
  const std::string png = "out '`touch pwned`\" @x $(touch pwned).png";
  const auto o = run_tool({"--replot", kSweepCsv, "--plot", png, "--quiet"}, dir.path().string(),
                          Environment{{{"TMPDIR", tmp}}, {}}, std::chrono::seconds(60), kSweep);
  EXPECT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  EXPECT_FALSE(fs::exists(marker));
  EXPECT_FALSE(fs::exists(tmp + "/pwned"));
  EXPECT_TRUE(is_png(dir / png)) << o.describe();
  EXPECT_TRUE(fs::is_empty(tmp)) << "the plot folder was left behind";
}

bool alive(pid_t pid) { return ::kill(pid, 0) == 0; }

// A signal while gnuplot runs: a stand-in gnuplot (first on PATH) writes its pid and waits.
void expect_clean_stop(const std::string& program, const std::vector<std::string>& args,
                       const std::string& extra_file, const std::string& extra_text, int signal) {
  TempDir dir;
  const std::string bin = dir / "bin", tmp = dir / "tmp", pid_file = dir / "gnuplot.pid";
  fs::create_directories(bin);
  fs::create_directories(tmp);
  spit(bin + "/gnuplot", "#!/bin/sh\necho $$ > '" + pid_file + "'\nexec sleep 60\n");
  fs::permissions(bin + "/gnuplot", fs::perms::owner_all);
  if (!extra_file.empty()) spit(dir / extra_file, extra_text);
  const char* path = std::getenv("PATH");
  Process p(args, dir.path().string(),
            Environment{{{"PATH", bin + ":" + (path ? path : "/usr/bin:/bin")}, {"TMPDIR", tmp}}, {}},
            program);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (slurp(pid_file).empty() && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the pid written, not half of it
  const pid_t gnuplot = static_cast<pid_t>(std::atol(slurp(pid_file).c_str()));
  ASSERT_GT(gnuplot, 0) << "the stand-in gnuplot did not start\n" << p.stderr_so_far();
  ASSERT_FALSE(names_in(tmp).empty()) << "no plot folder while gnuplot runs";
  p.send(signal);
  const auto o = p.wait(std::chrono::seconds(30));
  EXPECT_TRUE(o.exited && o.exit_code == 128 + signal) << o.describe();
  EXPECT_EQ(names_in(tmp), std::set<std::string>{}) << "a qrl-plot-* folder was left behind";
  const auto reaped = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (alive(gnuplot) && std::chrono::steady_clock::now() < reaped)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(alive(gnuplot)) << "gnuplot outlived the tool";
  if (alive(gnuplot)) ::kill(gnuplot, SIGKILL);
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

TEST(Plotting, SweepStoppedBySignalLeavesNoFolderNorGnuplot) {
  for (int signal : {SIGTERM, SIGINT})
    expect_clean_stop(kSweep, {"--replot", kSweepCsv, "--plot", "out.png", "--quiet"}, "", "", signal);
}

TEST(Plotting, ConvergenceStoppedBySignalLeavesNoFolderNorGnuplot) {
  expect_clean_stop(kConvergence, {"--from-csv", "in.csv", "--png", "out.png"}, "in.csv",
                    convergence_csv("title", "static-cg-block-jacobi"), SIGTERM);
}

}  // namespace
