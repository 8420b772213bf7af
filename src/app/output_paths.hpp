#pragma once
// The file options of a qrl tool, checked right after the command line is parsed and before any
// work, so that a run never destroys what it was given: an output that is the input file (or
// another output) would overwrite it with the results; an empty name or one that looks like an
// option ("--json -q") is a mistake, not a file name.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace qrl::internal {

// Throws qrl::InvalidInput naming the option when a given option of `inputs` or `outputs` (flags
// such as "--network", "--json") has an empty value, a value that starts with '-' ("-" included:
// qrl has no stdin/stdout name), or an output names an existing directory, a folder that does not
// exist, or the same file as an input or another output (after following links; "./a" is "a").
// Two outputs may share a character device (/dev/null).
void check_file_options(const CLI::App& app, const std::vector<std::string>& inputs,
                        const std::vector<std::string>& outputs);

// Whether a and b name the same file: the same device and inode when both exist, else the same
// absolute path after symbolic links are followed.
bool same_file(const std::string& a, const std::string& b);

}  // namespace qrl::internal
