// `landscape eval labels|traj|map|dynamic-map PRED GT`: metrics against ground truth, as a table or JSON;
// `landscape eval revisit-fit LOG TUM...`: how well trajectories fit a log's revisits, without ground truth.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/atomic_output.h"
#include "landscape/core/error.h"
#include "landscape/eval/evaluation.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/log_reader.h"
#include "landscape/io/scan_cloud.h"

namespace landscape::cli {
namespace {

struct EvalOptions {
  std::string predicted, truth;
  std::string json;  // file, or "-" for stdout instead of the table
  bool no_align = false, align = false;
  bool by_index = false;
  double tolerance = kMapTolerance;
  double max_dt = 0.02;
  double relation_max_dt = kRelationTimeTolerance;
  double distance = kDynamicMapDistance;
  // revisit-fit
  std::string log;
  std::vector<std::string> trajectories;
  RevisitFitParams revisit;
  Format format = Format::Auto;
  BagTopics topics;
};

void emit(const EvalOptions& opt, const nlohmann::json& j,
          const std::vector<std::pair<std::string, std::string>>& rows) {
  if (opt.json == "-") {
    std::cout << j.dump(2) << "\n";
    return;
  }
  for (const auto& [k, v] : rows) std::printf("%-26s %s\n", k.c_str(), v.c_str());
  if (!opt.json.empty()) writeTextAtomic(opt.json, j.dump(2) + "\n");
}

std::string num(double v, int precision = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

void runLabels(const EvalOptions& opt) {
  const LabelMetrics m =
      evaluateLabels(readLabels(opt.predicted), readLabels(opt.truth), opt.predicted, opt.truth);
  const nlohmann::json j = {{"predicted", opt.predicted},
                            {"truth", opt.truth},
                            {"true_positive", m.true_positive},
                            {"false_positive", m.false_positive},
                            {"false_negative", m.false_negative},
                            {"true_negative", m.true_negative},
                            {"excluded", m.excluded},
                            {"precision", m.precision},
                            {"recall", m.recall},
                            {"f1", m.f1},
                            {"iou", m.iou},
                            {"static_accuracy", m.static_accuracy},
                            {"predicted_dynamic_rate", m.predicted_dynamic_rate},
                            {"true_dynamic_rate", m.true_dynamic_rate}};
  emit(opt, j,
       {{"dynamic precision", num(m.precision)},
        {"dynamic recall", num(m.recall)},
        {"dynamic F1", num(m.f1)},
        {"dynamic IoU", num(m.iou)},
        {"static accuracy", num(m.static_accuracy)},
        {"predicted dynamic rate", num(m.predicted_dynamic_rate)},
        {"true dynamic rate", num(m.true_dynamic_rate)},
        {"TP / FP / FN / TN", std::to_string(m.true_positive) + " / " + std::to_string(m.false_positive) +
                                  " / " + std::to_string(m.false_negative) + " / " +
                                  std::to_string(m.true_negative)},
        {"excluded (invalid in GT)", std::to_string(m.excluded)}});
}

void runTrajectory(const EvalOptions& opt) {
  Trajectory predicted = readTum(opt.predicted), truth = readTum(opt.truth);
  if (opt.by_index) {
    // pose i against pose i (logs whose stamps are all equal, such as freiburg-campus' FLASER lines)
    if (predicted.size() != truth.size())
      throw InputError(opt.predicted, 0,
                       "--by-index needs one pose per pose of " + opt.truth + " (" +
                           std::to_string(predicted.size()) + " against " + std::to_string(truth.size()) +
                           ")");
    for (std::size_t i = 0; i < predicted.size(); ++i) predicted[i].t = truth[i].t = static_cast<double>(i);
  }
  const TrajectoryMetrics m =
      evaluateTrajectory(predicted, truth, !opt.no_align, {1.0, 5.0}, opt.by_index ? 0.5 : opt.max_dt);
  nlohmann::json rpe = nlohmann::json::array();
  std::vector<std::pair<std::string, std::string>> rows = {
      {"matched poses", std::to_string(m.matched) + " (" + std::to_string(m.unmatched) + " unmatched)"},
      {"alignment x y yaw", opt.no_align ? "none (--no-align)"
                                         : num(m.alignment.x) + " " + num(m.alignment.y) + " " +
                                               num(m.alignment.theta * 180 / M_PI, 3) + " deg"},
      {"ATE RMSE (m)", num(m.ate_rmse)},
      {"ATE mean (m)", num(m.ate_mean)},
      {"ATE max (m)", num(m.ate_max)}};
  for (const auto& e : m.rpe) {
    rpe.push_back({{"delta_m", e.delta},
                   {"pairs", e.pairs},
                   {"translation_rmse_m", e.translation_rmse},
                   {"rotation_rmse_deg", e.rotation_rmse_deg}});
    rows.push_back({"RPE " + num(e.delta, 0) + " m (m / deg)", num(e.translation_rmse) + " / " +
                                                                   num(e.rotation_rmse_deg, 3) + " (" +
                                                                   std::to_string(e.pairs) + " pairs)"});
  }
  const nlohmann::json j = {
      {"predicted", opt.predicted},
      {"truth", opt.truth},
      {"matched", m.matched},
      {"unmatched", m.unmatched},
      {"aligned", !opt.no_align},
      {"alignment", {{"x", m.alignment.x}, {"y", m.alignment.y}, {"yaw", m.alignment.theta}}},
      {"ate_rmse_m", m.ate_rmse},
      {"ate_mean_m", m.ate_mean},
      {"ate_max_m", m.ate_max},
      {"rpe", rpe}};
  emit(opt, j, rows);
}

void runMap(const EvalOptions& opt) {
  const OccupancyGrid predicted = readOccupancyGrid(opt.predicted);
  const OccupancyGrid reference = readOccupancyGrid(opt.truth);
  // Frames differ for the Wean map (not a map_server YAML): search the alignment then.
  const bool wean =
      opt.truth.find(".yaml") == std::string::npos && opt.truth.find(".yml") == std::string::npos;
  const bool search = opt.align || (wean && !opt.no_align);
  const MapMetrics m = evaluateMap(predicted, reference, opt.tolerance, search);
  const nlohmann::json j = {
      {"predicted", opt.predicted},
      {"reference", opt.truth},
      {"tolerance_m", opt.tolerance},
      {"aligned", search},
      {"alignment", {{"x", m.alignment.x}, {"y", m.alignment.y}, {"yaw", m.alignment.theta}}},
      {"alignment_score_m", m.alignment_score},
      {"predicted_occupied", m.predicted_occupied},
      {"reference_occupied", m.reference_occupied},
      {"observed_reference", m.observed_reference},
      {"occupied_precision", m.precision},
      {"occupied_recall", m.recall},
      {"ghosts", m.ghosts},
      {"ghost_fraction", m.ghost_fraction}};
  emit(opt, j,
       {{"alignment x y yaw", search ? num(m.alignment.x, 3) + " " + num(m.alignment.y, 3) + " " +
                                           num(m.alignment.theta * 180 / M_PI, 2) + " deg"
                                     : "identity"},
        {"alignment score (m)", num(m.alignment_score)},
        {"occupied precision", num(m.precision) + " (" + std::to_string(m.matched_predicted) + " / " +
                                   std::to_string(m.predicted_occupied) + ")"},
        {"occupied recall", num(m.recall) + " (" + std::to_string(m.matched_reference) + " / " +
                                std::to_string(m.observed_reference) + " observed)"},
        {"ghost fraction", num(m.ghost_fraction) + " (" + std::to_string(m.ghosts) + " cells)"},
        {"tolerance (m)", num(opt.tolerance, 3)}});
}

/// A DynamicMap score, or why there is none (NaN: 0 / 0).
std::string score(double value, const std::string& kind) {
  return std::isnan(value) ? "undefined (no " + kind + " point in the ground truth)" : num(value, 2);
}

void runDynamicMap(const EvalOptions& opt) {
  const DynamicMapMetrics m = evaluateDynamicMapFiles(opt.predicted, opt.truth, opt.distance);
  const nlohmann::json j = {{"output", opt.predicted},
                            {"truth", opt.truth},
                            {"distance_m", opt.distance},
                            {"output_points", m.output_points},
                            {"static_points", m.static_points},
                            {"dynamic_points", m.dynamic_points},
                            {"kept_static", m.kept_static},
                            {"removed_dynamic", m.removed_dynamic},
                            {"sa", m.sa},
                            {"da", m.da},
                            {"aa", m.aa},
                            {"ha", m.ha}};
  emit(opt, j,
       {{"SA (static kept, %)", score(m.sa, "static") + " (" + std::to_string(m.kept_static) + " / " +
                                    std::to_string(m.static_points) + ")"},
        {"DA (dynamic removed, %)", score(m.da, "dynamic") + " (" + std::to_string(m.removed_dynamic) +
                                        " / " + std::to_string(m.dynamic_points) + ")"},
        {"AA = sqrt(SA DA)", score(m.aa, "static or dynamic")},
        {"HA = 2 SA DA / (SA + DA)", score(m.ha, "static or dynamic")},
        {"output points", std::to_string(m.output_points)},
        {"distance (m)", num(opt.distance, 3)}});
}

nlohmann::json statisticsJson(const ErrorStatistics& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"max", s.max}};
}

std::string meanStd(const ErrorStatistics& s, int precision) {
  return num(s.mean, precision) + " +- " + num(s.std, precision) + " (max " + num(s.max, precision) + ")";
}

void runRelations(const EvalOptions& opt) {
  const RelationMetrics m =
      evaluateRelations(readTum(opt.predicted), readRelations(opt.truth), opt.relation_max_dt);
  if (m.unmatched > 0)
    std::fprintf(stderr,
                 "eval relations: %zu of %zu relations have no pose within %g s in %s (first at %s:%zu)\n",
                 m.unmatched, m.matched + m.unmatched, opt.relation_max_dt, opt.predicted.c_str(),
                 opt.truth.c_str(), m.unmatched_lines.front());
  const nlohmann::json j = {{"trajectory", opt.predicted},
                            {"relations", opt.truth},
                            {"max_dt_s", opt.relation_max_dt},
                            {"matched", m.matched},
                            {"unmatched", m.unmatched},
                            {"unmatched_lines", m.unmatched_lines},
                            {"translation_m", statisticsJson(m.translation)},
                            {"rotation_deg", statisticsJson(m.rotation_deg)},
                            {"translation_squared_m2", statisticsJson(m.translation_squared)},
                            {"rotation_squared_deg2", statisticsJson(m.rotation_squared_deg)}};
  emit(opt, j,
       {{"relations matched", std::to_string(m.matched) + " (" + std::to_string(m.unmatched) + " unmatched)"},
        {"translation, abs (m)", meanStd(m.translation, 4)},
        {"rotation, abs (deg)", meanStd(m.rotation_deg, 3)},
        {"translation, sq (m^2)", meanStd(m.translation_squared, 5)},
        {"rotation, sq (deg^2)", meanStd(m.rotation_squared_deg, 3)}});
}

void runRevisitFit(const EvalOptions& opt) {
  const RevisitFit fit =
      evaluateRevisitFitOnLog(opt.log, opt.format, opt.topics, opt.trajectories, opt.revisit);
  nlohmann::json per = nlohmann::json::array();
  std::vector<std::pair<std::string, std::string>> rows = {{"revisit pairs", std::to_string(fit.pairs)}};
  for (std::size_t k = 0; k < opt.trajectories.size(); ++k) {
    per.push_back(
        {{"trajectory", opt.trajectories[k]}, {"residual_m", fit.residual[k]}, {"best_pairs", fit.best[k]}});
    rows.push_back({opt.trajectories[k], num(1000.0 * fit.residual[k], 2) + " mm, lowest in " +
                                             std::to_string(fit.best[k]) + " pairs"});
  }
  const RevisitFitParams& s = opt.revisit;
  const nlohmann::json j = {{"log", opt.log},
                            {"pairs", fit.pairs},
                            {"trajectories", per},
                            {"settings",
                             {{"distance_m", s.distance},
                              {"yaw_rad", s.yaw},
                              {"min_separation", s.min_separation},
                              {"max_pairs", s.max_pairs},
                              {"max_gap_m", s.max_gap},
                              {"cap_m", s.cap},
                              {"kept_fraction", s.kept_fraction}}}};
  emit(opt, j, rows);
}

CLI::App* addPair(CLI::App* parent, const std::string& name, const std::string& help, EvalOptions& opt,
                  const std::string& what) {
  CLI::App* cmd = parent->add_subcommand(name, help);
  cmd->add_option("predicted", opt.predicted, "predicted " + what)->required();
  cmd->add_option("truth", opt.truth, "ground-truth / reference " + what)->required();
  cmd->add_option("--json", opt.json, "also write the metrics as JSON to this file ('-': stdout, no table)");
  return cmd;
}

}  // namespace

void addEvalCommand(CLI::App& app) {
  auto opt = std::make_shared<EvalOptions>();
  CLI::App* eval = app.add_subcommand("eval", "metrics against ground truth: labels, trajectories, maps");
  eval->require_subcommand(1);
  addPair(eval, "labels", "dynamic precision / recall / F1 / IoU of a labels CSV", *opt, "labels CSV")
      ->callback([opt] { runLabels(*opt); });
  CLI::App* traj =
      addPair(eval, "traj", "ATE and RPE (1 m, 5 m) of a TUM trajectory", *opt, "TUM trajectory");
  traj->add_flag("--no-align", opt->no_align, "no rigid SE(2) alignment before ATE");
  traj->add_option("--max-dt", opt->max_dt, "largest time difference of matched poses, s")
      ->capture_default_str();
  traj->add_flag("--by-index", opt->by_index,
                 "match pose i with pose i instead of by time stamp (both files one pose per scan)");
  traj->callback([opt] { runTrajectory(*opt); });
  CLI::App* relations = eval->add_subcommand("relations",
                                             "the Freiburg SLAM benchmark's metric (Kuemmerle et al. 2009): "
                                             "a TUM trajectory against a .relations file");
  relations
      ->add_option("predicted", opt->predicted, "TUM trajectory (stamps: the laser lines' ipc_timestamp)")
      ->required();
  relations->add_option("truth", opt->truth, "relations file: t1 t2 x y z roll pitch yaw a line")->required();
  relations->add_option("--json", opt->json,
                        "also write the metrics as JSON to this file ('-': stdout, no table)");
  relations
      ->add_option("--max-dt", opt->relation_max_dt,
                   "largest time difference of a relation's stamp and its pose, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  relations->callback([opt] { runRelations(*opt); });
  CLI::App* map = addPair(eval, "map", "occupied precision / recall and ghost fraction of a map", *opt,
                          "map (map_server YAML, or wean.dat[.gz])");
  map->add_option("--tolerance", opt->tolerance, "m a wall may be off and still match")
      ->capture_default_str();
  map->add_flag("--align", opt->align, "search the best rigid alignment (always done for wean.dat)");
  map->add_flag("--no-align", opt->no_align, "never search an alignment");
  map->callback([opt] { runMap(*opt); });
  CLI::App* dynamic =
      addPair(eval, "dynamic-map", "DynamicMap benchmark scores (SA, DA, AA, HA) of a cleaned 3D map", *opt,
              "cloud (the cleaned map; ground truth: intensity 1 marks dynamic points)");
  dynamic
      ->add_option("--distance", opt->distance,
                   "m: a ground-truth point is kept when an output point is this close")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  dynamic->callback([opt] { runDynamicMap(*opt); });
  CLI::App* revisit = eval->add_subcommand("revisit-fit",
                                           "how well trajectories lay a log's scans onto the scans they "
                                           "revisit (no ground truth; lower is better)");
  revisit->add_option("log", opt->log, "laser log (CMU, CARMEN, DP-SLAM)")->required();
  revisit
      ->add_option("trajectories", opt->trajectories,
                   "TUM trajectories of that log, one pose per scan (robot base)")
      ->required();
  revisit->add_option("--json", opt->json,
                      "also write the metrics as JSON to this file ('-': stdout, no table)");
  addLogOptions(*revisit, opt->format, opt->topics);
  revisit
      ->add_option("--distance", opt->revisit.distance,
                   "m: a revisit's two poses at most this far apart in every trajectory")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  revisit->add_option("--yaw", opt->revisit.yaw, "rad: ... and at most this much turned")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  revisit->add_option("--min-separation", opt->revisit.min_separation, "scans between a revisit's two scans")
      ->capture_default_str();
  revisit->add_option("--pairs", opt->revisit.max_pairs, "pairs scored (evenly strided over the revisits)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  revisit->callback([opt] { runRevisitFit(*opt); });
}

}  // namespace landscape::cli
