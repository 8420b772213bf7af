#include "app/output_paths.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

#include "app/atomic_file.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

namespace fs = std::filesystem;

std::string canonical_text(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(final_target(path), ec);
  if (ec) return path;
  const fs::path canonical = fs::weakly_canonical(absolute, ec);
  return (ec ? absolute.lexically_normal() : canonical).string();
}

void check_name(const std::string& flag, const std::string& value) {
  if (value.empty()) throw InvalidInput(flag + " is empty: allowed is a file name");
  if (value == "-")
    throw InvalidInput(flag + " = '-': allowed is a file name (qrl does not read or write "
                       "standard input/output as '-')");
  if (value[0] == '-')
    throw InvalidInput(flag + " = '" + value + "' looks like an option, not a file name: allowed is "
                       "a file name (write ./" + value + " for a file of that name)");
}

void check_output_place(const std::string& flag, const std::string& value) {
  std::string target;
  try {
    target = final_target(value);
  } catch (const Error& e) {
    throw InvalidInput(flag + " = '" + value + "': " + e.what());
  }
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode))
      throw InvalidInput(flag + " = '" + value + "' is a directory: allowed is a file name");
    if (!S_ISREG(st.st_mode) && !S_ISCHR(st.st_mode) && !S_ISFIFO(st.st_mode))
      throw InvalidInput(flag + " = '" + value + "' is not a regular file, a character device or "
                         "a FIFO: allowed is a file name");
    return;
  }
  const std::string folder = fs::path(target).parent_path().string();
  if (folder.empty()) return;
  if (::stat(folder.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR)
      throw InvalidInput(flag + " = '" + value + "': the folder '" + folder + "' does not exist");
  } else if (!S_ISDIR(st.st_mode)) {
    throw InvalidInput(flag + " = '" + value + "': '" + folder + "' is not a folder");
  }
}

bool is_character_device(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  return canonical_text(a) == canonical_text(b);
}

void check_file_options(const CLI::App& app, const std::vector<std::string>& inputs,
                        const std::vector<std::string>& outputs) {
  // (flag, value) of every given file option, inputs first.
  std::vector<std::pair<std::string, std::string>> given_inputs, given_outputs;
  for (const auto* list : {&inputs, &outputs})
    for (const auto& flag : *list) {
      const CLI::Option* option = app.get_option(flag);
      if (option->count() == 0) continue;
      for (const auto& value : option->results()) {
        check_name(flag, value);
        (list == &inputs ? given_inputs : given_outputs).emplace_back(flag, value);
      }
    }
  for (size_t k = 0; k < given_outputs.size(); ++k) {
    const auto& [flag, value] = given_outputs[k];
    check_output_place(flag, value);
    for (const auto& [in_flag, in_value] : given_inputs)
      if (same_file(value, in_value))
        throw InvalidInput(flag + " = '" + value + "' is the input " + in_flag + " '" + in_value +
                           "': writing it would destroy the input; allowed is another file name");
    for (size_t j = 0; j < k; ++j) {
      const auto& [other_flag, other_value] = given_outputs[j];
      if (same_file(value, other_value) && !is_character_device(value))
        throw InvalidInput(flag + " = '" + value + "' is the same file as " + other_flag + " '" +
                           other_value + "': allowed is a file name of its own");
    }
  }
}

}  // namespace qrl::internal
