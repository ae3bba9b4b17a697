#pragma once
// Where the command line finds its companions: the python plotting and report scripts, the
// shipped studies, its own executable (for steps run as subprocesses).
#include <filesystem>
#include <string>

namespace granseg::cli {

// A directory of the source tree (python, studies): next to the binary's build directory
// (build/granseg -> ../name), else the tree the build came from.
std::filesystem::path source_subdir(const std::string& name, const std::string& marker_file);
std::filesystem::path python_dir();
// Debian's python3 has python3-matplotlib; a python3 earlier on PATH (pyenv) may not.
std::string python_interpreter();
std::filesystem::path self_executable();
std::string shell_quote(const std::string& s);

}  // namespace granseg::cli
