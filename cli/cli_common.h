#pragma once

#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "ident/support/error.h"
#include "ident/support/internal/interrupt.h"
#include "ident/support/internal/nearest_names.h"
#include "tasks/model_choice.h"

namespace ident {

/// Parses the command line with the toolkit's exit codes: 0 after --help,
/// 2 for bad usage. Returns -1 when the program should go on.
inline int ParseCommandLine(CLI::App& app, int argc, char** argv) {
  // One line, like the input errors: "<program>: usage: <what> (see --help)".
  std::string program = argc > 0 ? argv[0] : "ident";
  program = program.substr(program.find_last_of('/') + 1);
  app.failure_message([program](const CLI::App*, const CLI::Error& e) {
    return program + ": usage: " + e.what() + " (see --help)\n";
  });
  // A word that starts with '-' but is no option is named as such, and a
  // file so named is shown how to pass it (CLI11 would report it as a
  // missing positional argument).
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") break;
    if (word.size() < 2 || word[0] != '-' ||
        std::isdigit(static_cast<unsigned char>(word[1])) || word[1] == '.') {
      continue;
    }
    const std::string name = word.substr(0, word.find('='));
    const bool known =
        app.get_option_no_throw(name) != nullptr ||
        (word[1] != '-' && app.get_option_no_throw(word.substr(0, 2)));
    if (known) continue;
    std::error_code ec;
    std::string hint;
    if (std::filesystem::exists(word, ec)) {
      hint = "; for the file of that name write ./" + word;
    } else if (name.rfind("--", 0) == 0) {
      // A misspelt option: the nearest ones (at most a third of its
      // letters off, so that a word of another kind gets no guess).
      std::vector<std::string> names;
      for (const CLI::Option* option : app.get_options()) {
        for (const std::string& long_name : option->get_lnames()) {
          names.push_back("--" + long_name);
        }
      }
      std::string nearest;
      int best = static_cast<int>(name.size()) / 3 + 1;
      for (const std::string& candidate : names) {
        const int d = internal::EditDistance(name, candidate);
        if (d < best) {
          best = d;
          nearest = candidate;
        }
      }
      if (!nearest.empty()) hint = "; did you mean " + nearest + "?";
    }
    std::fprintf(stderr,
                 "%s: usage: %s: not an option%s (see --help)\n",
                 program.c_str(),
                 word.c_str(),
                 hint.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  return -1;
}

/// The long names ("--order") of the options given on the command line:
/// what a task's options struct records in `given`.
inline std::set<std::string> GivenOptions(const CLI::App& app) {
  std::set<std::string> given;
  for (const CLI::Option* option : app.get_options()) {
    if (option->count() == 0) continue;
    for (const std::string& name : option->get_lnames()) {
      given.insert("--" + name);
    }
  }
  return given;
}

/// A usage error found after parsing (an option that has no effect in its
/// context): one line like CLI11's, exit code 2.
// The options that choose a URDF's model, the same on every executable.
inline void AddModelChoice(CLI::App& app, ModelChoice* chain) {
  app.add_option("--root", chain->root, "URDF root link (default: its root)");
  app.add_option("--tip", chain->tip,
                 "URDF tip link: a chain (default: the single leaf, or the "
                 "tree of all moving joints when the URDF branches)");
  app.add_option("--joints", chain->joints,
                 "PATTERN,...: the tree's joints, by name or shell pattern "
                 "(left_*); the other moving joints are held");
  app.add_option("--hold", chain->hold,
                 "NAME=VALUE: hold a moving joint off the chain (a finger) "
                 "at VALUE (rad or m) and merge its link into the one it "
                 "hangs from; default the middle of its range (repeatable)");
  app.add_option("--package-path", chain->package_path,
                 "folder searched first for package:// names: holding "
                 "packages, here or one level down (repeatable)");
}

inline int UsageError(const char* argv0, const std::string& why) {
  std::string program = argv0 ? argv0 : "ident";
  program = program.substr(program.find_last_of('/') + 1);
  std::fprintf(stderr, "%s: usage: %s (see --help)\n", program.c_str(), why.c_str());
  return 2;
}

/// Option checks whose messages read like the toolkit's: "expected a
/// number >= 0, got -5" (CLI11's own print the whole double range).
inline CLI::Validator AtLeastZero() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value) || !(value >= 0)) {
          return "expected a number >= 0, got " + text;
        }
        return {};
      },
      "NUMBER>=0");
}
inline CLI::Validator AboveZero() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value) || !(value > 0)) {
          return "expected a number > 0, got " + text;
        }
        return {};
      },
      "NUMBER>0");
}

/// Runs the body of a front end: bad input prints one line
/// "<program>: error: <message>" and exits 1; SIGINT/SIGTERM remove the
/// unfinished outputs and exit 130/143.
template <typename Body>
int RunFrontEnd(const char* program, Body body) {
  InstallInterruptHandler(program);
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace ident
