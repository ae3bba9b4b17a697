#pragma once
// Usage errors and the argument checks of the command line. Every usage error exits with
// status 2, as config errors do; CLI11's own checks are replaced where their messages print
// the limits of a double (PositiveNumber: "not in range 0.000000 to 1797...").
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include <CLI/CLI.hpp>

namespace granseg::cli {

// The exit status of every usage or config error.
inline constexpr int kUsageErrorExit = 2;

// A command line that asks for something granseg will not do (an --out holding a finished
// run, --resume with a config): main() prints it and exits with kUsageErrorExit.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A CLI11 error with exactly this message (RequiredError(name) would append " is required").
inline CLI::RequiredError missing_arguments(const std::string& message) {
  return CLI::RequiredError(message, CLI::ExitCodes::RequiredError);
}

namespace detail {
inline CLI::Validator number_check(const char* name, bool (*allowed)(double), const char* rule) {
  return CLI::Validator(
      [allowed, rule](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
          return "'" + text + "' is not a number";
        if (!allowed(v)) return "'" + text + "' is not allowed: must be " + rule;
        return {};
      },
      name);
}
}  // namespace detail

// A finite number > 0.
inline CLI::Validator positive_number() {
  return detail::number_check("POSITIVE", [](double v) { return v > 0.0; }, "> 0");
}
// A finite number >= 0.
inline CLI::Validator non_negative_number() {
  return detail::number_check("NON-NEGATIVE", [](double v) { return v >= 0.0; }, ">= 0");
}

// --out DIR of every command: a directory, or a path one can create (its nearest existing
// ancestor a directory), checked before anything runs or is written. (Not whether it is
// writable: reproduce --plan only reads its --out, and root may write anywhere.)
inline CLI::Validator out_directory() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (text.empty()) return "an empty path";
        if (fs::is_symlink(text, ec) && !fs::exists(text, ec)) return text + " is a symbolic link to nothing";
        if (fs::exists(text, ec) && !fs::is_directory(text, ec)) return text + " is a file, not a directory";
        fs::path p = fs::absolute(text, ec);
        while (!ec && p.has_parent_path() && p != p.parent_path() && !fs::exists(p, ec)) p = p.parent_path();
        if (ec || !fs::is_directory(p, ec)) return text + " cannot be created: " + p.string() + " is not a directory";
        return {};
      },
      "DIR");
}

// --out of the commands that write their own layout (flux, sweep, reproduce, model, design):
// not a directory that holds a run of `granseg run` (its config.toml, written first), whose
// files theirs would mix with (flux.csv beside a run's outputs) or replace (model's
// summary.json and timeseries.csv).
inline CLI::Validator not_a_run_directory() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(std::filesystem::path(text) / "config.toml", ec)) return {};
        return text + " holds a run of granseg run (config.toml): this command would mix its outputs with the "
                      "run's. Give another directory";
      },
      "");
}

// --jobs of flux, sweep and reproduce: 0 (the default) means one run per core.
inline constexpr const char* kJobsHelp = "runs at the same time; 0 (the default): one per core";
inline CLI::Validator jobs_range() { return CLI::Range(0, 4096); }

}  // namespace granseg::cli
