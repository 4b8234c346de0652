#pragma once
// Checks for numeric command-line options (CLI11 validators). CLI11's own Range lets NaN through
// (every comparison with NaN is false) and says nothing of infinities: these refuse anything that
// is not a finite number inside the range, and CLI11 puts the option's own name in the message.
// cli_parse runs CLI11's parse with the tool's own error line.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

namespace engine::core {

/// A finite number in [lo, hi].
inline CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const char* s = text.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s, &end);
        if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v))
          return fmt::format("'{}' is not a finite number", text.substr(0, 40));
        if (v < lo || v > hi) return fmt::format("{} is outside [{}, {}]", text.substr(0, 40), lo, hi);
        return {};
      },
      fmt::format("in [{}, {}]", lo, hi));
}

/// A whole number in [lo, hi].
inline CLI::Validator whole_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const char* s = text.c_str();
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(s, &end, 10);
        if (end == s || *end != '\0') return fmt::format("'{}' is not a whole number", text.substr(0, 40));
        if (errno == ERANGE) return fmt::format("{} is outside [{}, {}]", text.substr(0, 40), lo, hi);
        if (v < lo || v > hi) return fmt::format("{} is outside [{}, {}]", v, lo, hi);
        return {};
      },
      fmt::format("in [{}, {}]", lo, hi));
}

/// A path that is not empty (`--index ""` from a script's unset variable would otherwise read as
/// "no index given" and quietly do something else).
inline CLI::Validator non_empty_path() {
  return CLI::Validator([](std::string& text) -> std::string { return text.empty() ? "an empty path" : std::string(); }, "PATH");
}

/// The exit status of a command line that cannot be parsed (an unknown option, a bad value).
inline constexpr int kUsageError = 2;

/// Parses the command line. nullopt: parsed, go on. Otherwise the tool's exit status: 0 after
/// --help (printed as CLI11 prints it), kUsageError after one "TOOL: error: MESSAGE" line and a
/// pointer to the help of the command given (`TOOL COMMAND --help`) on stderr, as every other error
/// of the tools reads (CLI11's own exit() prints the message bare and exits 105-109).
inline std::optional<int> cli_parse(CLI::App& app, const char* tool, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {  // a callback's own exit status
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    // CLI11 reads an unknown command, or an option before any command, as a missing command ("A
    // subcommand is required"): name what was given and the commands there are
    const auto commands = app.get_subcommands([](const CLI::App*) { return true; });
    if (!commands.empty() && app.get_subcommands().empty() && argc > 1 &&
        std::none_of(commands.begin(), commands.end(), [&](const CLI::App* c) { return c->check_name(argv[1]); })) {
      std::string names;
      for (const auto* c : commands) names += (names.empty() ? "" : ", ") + c->get_name();
      what = fmt::format("unknown command '{}' (commands: {})", std::string(argv[1]).substr(0, 40), names);
    }
    for (auto& c : what)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
    std::string help = tool;
    for (const auto* sub : app.get_subcommands()) help += " " + sub->get_name();
    std::fprintf(stderr, "%s: error: %s\nRun '%s --help' for more information.\n", tool, what.c_str(), help.c_str());
    return kUsageError;
  }
}

}  // namespace engine::core
