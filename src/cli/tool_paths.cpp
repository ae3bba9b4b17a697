#include "cli/tool_paths.hpp"

namespace granseg::cli {

std::filesystem::path source_subdir(const std::string& name, const std::string& marker_file) {
  const auto candidate = self_executable().parent_path().parent_path() / name;
  if (std::filesystem::exists(candidate / marker_file)) return candidate;
  return std::filesystem::path(GRANSEG_SOURCE_DIR) / name;
}

std::filesystem::path python_dir() { return source_subdir("python", "granseg_plot.py"); }

std::string python_interpreter() {
  if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

std::filesystem::path self_executable() {
  std::error_code ec;
  std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) return "granseg";
  // Rebuilt while running (a long reproduce): the link names the unlinked file; the new one
  // at the same path is what the user wants run.
  const std::string deleted = " (deleted)";
  if (exe.size() > deleted.size() && exe.compare(exe.size() - deleted.size(), deleted.size(), deleted) == 0)
    exe.resize(exe.size() - deleted.size());
  return exe;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += (ch == '\'') ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

}  // namespace granseg::cli
