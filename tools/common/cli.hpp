// SPDX-License-Identifier: MIT
#pragma once
// Small GNU-style option parser shared by every signts subcommand, plus the
// exit codes and the one-line error format (docs/tools/README.md).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "signts/core/error.hpp"

namespace signts::tools {

/// Documented exit codes (docs/tools/README.md).
enum ExitCode : int {
  kExitOk = 0,           ///< success, or check passed
  kExitCheckFailed = 1,  ///< a check found violations (bitrate budget, ...)
  kExitUsage = 2,        ///< bad command line
  kExitBadInput = 3,     ///< input unreadable or malformed
  kExitOutput = 4,       ///< output or I/O error
  kExitInternal = 70,    ///< internal error (caught exception)
};

struct OptionSpec {
  std::string long_name;  ///< without the leading "--"
  char short_name = 0;    ///< 0 if none
  std::string metavar;    ///< empty for a flag that takes no value
  std::string help;
  bool repeatable = false;
};

/// Parses `signts COMMAND [options] [positionals]`. Accepts --name=value,
/// --name value, -x value, -xVALUE, bundled short flags, and "--" to end
/// options. "-" alone is a positional (standard input/output).
class ArgParser {
 public:
  ArgParser(std::string command, std::string usage, std::string summary);
  ArgParser& flag(std::string long_name, char short_name, std::string help);
  ArgParser& option(std::string long_name, char short_name, std::string metavar, std::string help,
                    bool repeatable = false);
  /// Free text appended to --help (examples, notes).
  ArgParser& epilog(std::string text);

  /// Returns false on a usage error (message() says why) or when --help was
  /// given (help_requested() is then true and the help was printed).
  bool parse(int argc, char** argv);
  bool help_requested() const { return help_; }
  const std::string& message() const { return message_; }
  std::string help_text() const;

  bool has(const std::string& long_name) const;
  std::optional<std::string> get(const std::string& long_name) const;
  std::string get_or(const std::string& long_name, const std::string& fallback) const;
  std::vector<std::string> get_all(const std::string& long_name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  int verbosity() const;  ///< number of -v minus number of -q

  const std::string& command() const { return command_; }

 private:
  const OptionSpec* find_long(const std::string& name) const;
  const OptionSpec* find_short(char c) const;
  std::string command_, usage_, summary_, epilog_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positionals_;
  std::string message_;
  bool help_ = false;
};

/// Prints "signts CMD: error: MESSAGE" to stderr and returns `code`.
int fail(const std::string& command, const std::string& message, int code);
/// Same, for a library error (its message() names file and place).
int fail(const std::string& command, const core::Error& error, int code);
/// Usage error: prints the message and a hint to --help, returns kExitUsage.
int usage_error(const ArgParser& args);
/// Prints "signts CMD: warning: MESSAGE" to stderr.
void warn(const std::string& command, const std::string& message);
/// Prints "signts CMD: MESSAGE" to stderr: what -v tells, not a fallback.
void note(const std::string& command, const std::string& message);

/// Parses numbers with a clear error for the option name.
std::optional<double> parse_double(const std::string& text);
std::optional<std::int64_t> parse_int(const std::string& text);  ///< decimal or 0x hex
/// Rates: signts::ts::parse_rate_text (the one rate parser).

/// The exit code of a library error from a command's main work (decision
/// 0001): Io (the output, or reading failing midway) -> kExitOutput, every
/// other code (the input) -> kExitBadInput. Usage errors are found before.
int exit_code_for(const core::Error& error);

/// Flushes standard output at a command's end and returns `rc`, or, when a
/// write to it failed (a full disk under `> report.json`, a closed pipe) and
/// `rc` was 0, says so and returns kExitOutput: a report that did not reach
/// its file is not a success.
int finish_stdout(const std::string& command, int rc);

/// Called first in every executable's main(): SIGPIPE is ignored, so that a
/// reader that closes its end (`signts mux ... -o - | head -c 1000`, a `tsp`
/// that exits) makes the next write fail with EPIPE. The command then ends
/// as on any other output error: a one-line message and kExitOutput, its
/// temporaries removed, instead of dying silently by the signal (exit 141).
void ignore_sigpipe();

}  // namespace signts::tools
