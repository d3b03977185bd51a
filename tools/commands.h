#pragma once
// The `landscape` subcommands. Each add*Command registers one subcommand with its options and
// a callback; errors leave as landscape::InputError / OutputError and become exit code 2.

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

#include "landscape/classifier/landscape_classifier.h"
#include "landscape/core/format.h"
#include "landscape/core/progress.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/log_reader.h"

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
/// The word of options whose value the program chooses from the data (--voxel, --huber, --max-range).
constexpr const char* kAuto = "auto";
/// A CLI11 check: `auto`, or a finite number of at least `min` (the unit named in the error).
CLI::Validator autoOrNumber(double min, const std::string& unit);

/// --format, and the topic options of ROS 1 bags (--scan-topic, --odom-topic).
void addLogOptions(CLI::App& command, Format& format, BagTopics& topics);

/// Adds `--points-frame` (auto, world, sensor) bound to `points`: a 3D sequence's point frame.
void addPointsFrameOption(CLI::App& command, PointsFrame& points);

/// Adds `--window-reach` and `--min-window` (when the 2D classifier abstains) bound to `params`.
void addWindowEvidenceOptions(CLI::App& command, ClassifierParams& params);

/// \brief Thrown at the next progress step after SIGINT or SIGTERM: the command unwinds, its
/// staged outputs are removed, main() says so and exits 128 + signal.
struct Interrupted : std::runtime_error {
  int signal;
  explicit Interrupted(int sig);
};
/// SIGINT / SIGTERM set a flag (a second one kills at once); checkInterrupted() throws on it.
void installInterruptHandlers();
void checkInterrupted();

using landscape::Progress;

}  // namespace landscape::cli
