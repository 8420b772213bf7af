#pragma once
// gnuplot for every qrl tool, run so that nothing from a user or a file is code to it:
//   - text goes into the script only through gnuplot_quoted() (gnuplot substitutes `command` and
//     @macro in double-quoted strings and bare words, but not in single-quoted ones);
//   - gnuplot runs in a private temporary folder as its working directory, so the script names
//     its files by plain relative names and no path (TMPDIR, the output) ever reaches it;
//   - it is started with fork/exec, no shell, and ends with the tool (app/child_process.hpp);
//   - the PNG it renders is written to the output with write_file_atomically.
// The folder is removed afterwards, and also when a signal ends the tool (remove_plot_folder()
// in its handler, after kill_child_processes()).
#include <string>
#include <vector>

namespace qrl::internal {

// A gnuplot single-quoted string of `text`: a quote doubled, and every control character (a
// newline would end the command) a space. Give text that is not the tool's own `noenhanced`, or
// its ^ _ @ & ~ { } are read as enhanced-text markup.
std::string gnuplot_quoted(const std::string& text);

class GnuplotFolder {
 public:
  // The file the script must write (set output gnuplot_quoted(GnuplotFolder::kImage)).
  static constexpr const char* kImage = "plot.png";

  // Creates $TMPDIR/qrl-plot-XXXXXX (/tmp without TMPDIR); throws qrl::Error if it cannot.
  GnuplotFolder();
  ~GnuplotFolder();
  GnuplotFolder(const GnuplotFolder&) = delete;
  GnuplotFolder& operator=(const GnuplotFolder&) = delete;

  // Writes a file for the script to read (by gnuplot_quoted(name)); name is a plain file name.
  void write(const std::string& name, const std::string& content);

  // Runs gnuplot on `script`, then writes the PNG it made to `output`. Throws qrl::Error if
  // gnuplot cannot be run or fails (its messages are in the text) or the output cannot be written.
  void render_png(const std::string& script, const std::string& output);

 private:
  std::string path(const std::string& name);  // and registers it for removal
  std::string folder_;
  std::vector<std::string> files_;
  int slot_ = -1;
};

// For signal handlers (async-signal-safe): removes the plot folder still in use and its files.
void remove_plot_folder() noexcept;

}  // namespace qrl::internal
