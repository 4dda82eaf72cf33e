// Shared pieces of the subcommands: argument parsing with exit codes, error reporting.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <string>

#include "brickkit/errors.hpp"

namespace brickkit::cli {

// Parses argv into app and runs body. Bad arguments and InputError: message, exit 2.
// BackendError: message, exit 3. --help: exit 0.
inline int RunCommand(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "brickkit " << app.get_name() << ": " << e.what() << "\n"
              << "run 'brickkit " << app.get_name() << " --help' for usage\n";
    return 2;
  }
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "brickkit " << app.get_name() << ": " << e.what() << "\n";
    return 2;
  } catch (const BackendError& e) {
    std::cerr << "brickkit " << app.get_name() << ": backend fault: " << e.what() << "\n";
    return 3;
  }
}

// A seed argument: a whole number >= 0.
inline uint64_t ParseSeed(const std::string& text, const std::string& flag) {
  try {
    size_t used = 0;
    const unsigned long long v = std::stoull(text, &used);
    ThrowUnless(used == text.size() && text[0] != '-', "");
    return v;
  } catch (...) {
    throw InputError(flag + ": expected a whole number >= 0, got '" + text + "'");
  }
}

}  // namespace brickkit::cli
