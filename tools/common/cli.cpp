// SPDX-License-Identifier: MIT
#include "cli.hpp"

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

namespace signts::tools {

ArgParser::ArgParser(std::string command, std::string usage, std::string summary)
    : command_(std::move(command)), usage_(std::move(usage)), summary_(std::move(summary)) {
  flag("help", 'h', "show this help and exit");
  flag("verbose", 'v', "more detail on stderr (repeatable)");
  flag("quiet", 'q', "no progress or warnings on stderr");
}

ArgParser& ArgParser::flag(std::string long_name, char short_name, std::string help) {
  specs_.push_back({std::move(long_name), short_name, "", std::move(help), true});
  return *this;
}

ArgParser& ArgParser::option(std::string long_name, char short_name, std::string metavar, std::string help,
                             bool repeatable) {
  specs_.push_back({std::move(long_name), short_name, std::move(metavar), std::move(help), repeatable});
  return *this;
}

ArgParser& ArgParser::epilog(std::string text) {
  epilog_ = std::move(text);
  return *this;
}

const OptionSpec* ArgParser::find_long(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.long_name == name) return &s;
  return nullptr;
}

const OptionSpec* ArgParser::find_short(char c) const {
  for (const auto& s : specs_)
    if (s.short_name != 0 && s.short_name == c) return &s;
  return nullptr;
}

bool ArgParser::parse(int argc, char** argv) {
  bool options_done = false;
  auto store = [&](const OptionSpec& s, std::string v) -> bool {
    auto& slot = values_[s.long_name];
    if (!s.repeatable && !slot.empty()) {
      message_ = "option --" + s.long_name + " given twice";
      return false;
    }
    slot.push_back(std::move(v));
    return true;
  };
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (options_done || a == "-" || a.size() < 2 || a[0] != '-') {
      positionals_.push_back(a);
      continue;
    }
    if (a == "--") {
      options_done = true;
      continue;
    }
    if (a[1] == '-') {
      std::string name = a.substr(2), value;
      bool has_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_value = true;
      }
      const OptionSpec* s = find_long(name);
      if (s == nullptr) {
        message_ = "unknown option --" + name;
        return false;
      }
      if (s->metavar.empty()) {
        if (has_value) {
          message_ = "option --" + name + " takes no value";
          return false;
        }
        if (!store(*s, "")) return false;
        continue;
      }
      if (!has_value) {
        if (i + 1 >= argc) {
          message_ = "option --" + name + " needs a value (" + s->metavar + ")";
          return false;
        }
        value = argv[++i];
      }
      if (!store(*s, value)) return false;
      continue;
    }
    for (std::size_t k = 1; k < a.size(); ++k) {  // short options, possibly bundled
      const OptionSpec* s = find_short(a[k]);
      if (s == nullptr) {
        message_ = std::string("unknown option -") + a[k];
        return false;
      }
      if (s->metavar.empty()) {
        if (!store(*s, "")) return false;
        continue;
      }
      std::string value = a.substr(k + 1);
      if (value.empty()) {
        if (i + 1 >= argc) {
          message_ = std::string("option -") + a[k] + " needs a value (" + s->metavar + ")";
          return false;
        }
        value = argv[++i];
      }
      if (!store(*s, value)) return false;
      break;
    }
  }
  if (has("help")) {
    help_ = true;
    std::cout << help_text();
    return false;
  }
  return true;
}

std::string ArgParser::help_text() const {
  std::string out = "Usage: signts " + command_ + " " + usage_ + "\n" + summary_ + "\n\nOptions:\n";
  for (const auto& s : specs_) {
    std::string left = "  ";
    left += s.short_name ? std::string("-") + s.short_name + ", " : "    ";
    left += "--" + s.long_name;
    if (!s.metavar.empty()) left += " " + s.metavar;
    if (left.size() < 30)
      left.resize(30, ' ');
    else
      left += "  ";
    out += left + s.help + "\n";
  }
  if (!epilog_.empty()) out += "\n" + epilog_ + (epilog_.back() == '\n' ? "" : "\n");
  return out;
}

bool ArgParser::has(const std::string& long_name) const {
  auto it = values_.find(long_name);
  return it != values_.end() && !it->second.empty();
}

std::optional<std::string> ArgParser::get(const std::string& long_name) const {
  auto it = values_.find(long_name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::string ArgParser::get_or(const std::string& long_name, const std::string& fallback) const {
  auto v = get(long_name);
  return v ? *v : fallback;
}

std::vector<std::string> ArgParser::get_all(const std::string& long_name) const {
  auto it = values_.find(long_name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

int ArgParser::verbosity() const {
  return static_cast<int>(get_all("verbose").size()) - static_cast<int>(get_all("quiet").size());
}

int fail(const std::string& command, const std::string& message, int code) {
  std::fprintf(stderr, "signts %s: error: %s\n", command.c_str(), message.c_str());
  return code;
}

int fail(const std::string& command, const core::Error& error, int code) {
  return fail(command, error.message(), code);
}

int usage_error(const ArgParser& args) {
  std::fprintf(stderr, "signts %s: error: %s\nTry 'signts %s --help'.\n", args.command().c_str(),
               args.message().c_str(), args.command().c_str());
  return kExitUsage;
}

void warn(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "signts %s: warning: %s\n", command.c_str(), message.c_str());
}

void note(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "signts %s: %s\n", command.c_str(), message.c_str());
}

std::optional<double> parse_double(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_int(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 0);
  if (errno != 0 || end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

int exit_code_for(const core::Error& error) {
  return error.code == core::ErrorCode::Io ? kExitOutput : kExitBadInput;
}

int finish_stdout(const std::string& command, int rc) {
  errno = 0;
  const bool failed = std::fflush(stdout) != 0 || std::ferror(stdout) != 0;
  if (!failed) return rc;
  const int e = errno;
  const std::string why = e != 0 ? std::strerror(e) : "write error";
  if (rc != kExitOk) return rc;  // the command already failed and said why
  return fail(command, "standard output: " + why, kExitOutput);
}

void ignore_sigpipe() { std::signal(SIGPIPE, SIG_IGN); }

}  // namespace signts::tools
