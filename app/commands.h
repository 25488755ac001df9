#pragma once
// Subcommands of the `justask` command line (wiring only: the work lives in the libraries).

#include <CLI/CLI.hpp>

#include <string>

namespace justask::app {

/// Whether the top-level subcommand `name` runs torch (agents, the CNN, their benchmarks, the
/// demo) or reports on it (doctor): main() then lets torch's idle threads wait passively
/// (core/blas_kernels.h).
bool runsTorch(const std::string& name);

void addSimCommand(CLI::App& app);
void addEvalCommand(CLI::App& app);
void addBaselineCommand(CLI::App& app);
void addVocabCommand(CLI::App& app);
void addNavgraphCommand(CLI::App& app);
/// `navgraph build`, added under the `navgraph` subcommand.
void addNavgraphBuildCommand(CLI::App& navgraph);
void addSceneCommand(CLI::App& app);
void addTasksCommand(CLI::App& app);
void addDatasetCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
/// `bench render`, added under the `bench` subcommand.
void addRenderBenchCommand(CLI::App& bench);
/// `bench features`, added under the `bench` subcommand.
void addFeatureBenchCommand(CLI::App& bench);
void addRanksBenchCommand(CLI::App& bench);
/// `bench train`, added under the `bench` subcommand.
void addTrainBenchCommand(CLI::App& bench);
void addRenderCommands(CLI::App& app);
void addDoctorCommand(CLI::App& app);
void addFeaturesCommand(CLI::App& app);
void addCnnCommand(CLI::App& app);
void addDemoCommand(CLI::App& app);
/// `agent train|eval`.
void addAgentCommand(CLI::App& app);
/// `experiment mc|asa|noise`.
void addExperimentCommand(CLI::App& app);
/// `speaker train|eval|describe`.
void addSpeakerCommand(CLI::App& app);
/// `serve` (the asking web app).
void addServeCommand(CLI::App& app);
/// `bench serve`, added under the `bench` subcommand.
void addServeBenchCommand(CLI::App& bench);
/// `report RESULTS -o report.html`.
void addReportCommand(CLI::App& app);

}  // namespace justask::app
