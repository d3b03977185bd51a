#pragma once
// The `landscape` subcommands. Each add*Command registers one subcommand with its options and
// a callback; errors leave as landscape::InputError / OutputError and become exit code 2.

#include <string>

#include <CLI/CLI.hpp>

#include "landscape/format.h"

namespace landscape::cli {

void addInfoCommand(CLI::App& app);
void addConvertCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);
void addEvalCommand(CLI::App& app);
void addClassifyCommand(CLI::App& app);
void addRegisterCommand(CLI::App& app);
void addSlamCommand(CLI::App& app);
void addMapCommand(CLI::App& app);

/// Adds `--format` (auto, cmu, carmen, ...) bound to `format`.
void addFormatOption(CLI::App& command, Format& format);

/// True when stderr is a terminal (progress lines are drawn only then).
bool stderrIsTerminal();

/// Draws "\r<label> <done>[/<total>]" on stderr at most every 100 ms, when it is a terminal.
class Progress {
public:
  Progress(std::string label, std::size_t total = 0);
  void update(std::size_t done);
  void finish();

private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  double last_ = -1.0;
};

}  // namespace landscape::cli
