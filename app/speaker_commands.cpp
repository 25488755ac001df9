// `justask speaker train|eval|describe`: the speaker that labels paths with instructions.

#include <cstdio>
#include <memory>

#include "agent_setup.h"
#include "commands.h"
#include "justask/core/ranks.h"
#include "justask/agent/speaker.h"
#include "justask/core/error.h"
#include "justask/train/runs.h"

namespace justask::app {

namespace {

void addSpeakerTrain(CLI::App* cmd) {
  auto* t = cmd->add_subcommand("train", "Train a speaker with teacher forcing; BLEU on --val");
  auto w = std::make_shared<WorldOptions>();
  auto trainFile = std::make_shared<std::string>();
  auto val = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto o = std::make_shared<train::SpeakerTrainOptions>();
  auto quiet = std::make_shared<bool>(false);
  auto resume = std::make_shared<bool>(false);
  addWorldOptions(t, *w, false);  // the speaker reads feature stores
  t->add_option("--train", *trainFile, "R2R training task file")->required();
  t->add_option("--val", *val, "R2R task file for BLEU (best.pt by it)");
  t->add_option("--out", *out, "Run folder (log.csv, checkpoint.pt, best.pt, last.pt)")->required();
  t->add_option("--iterations", o->iterations, "Training iterations")->capture_default_str();
  t->add_option("--batch", o->batchSize, "Batch size")->capture_default_str();
  t->add_option("--lr", o->learningRate, "Adam learning rate")->capture_default_str();
  t->add_option("--hidden", o->model.hidden, "Hidden size")->capture_default_str();
  t->add_option("--word-embedding", o->model.wordEmbedding, "Word embedding size")->capture_default_str();
  t->add_option("--dropout", o->model.dropout, "Dropout")->capture_default_str();
  t->add_option("--eval-every", o->evalEvery, "Iterations between BLEU evaluations")->capture_default_str();
  t->add_option("--threads", o->threads, "Torch and OpenBLAS threads (0 = their own defaults)")->capture_default_str();
  t->add_option("--max-minutes", o->maxMinutes, "Stop after this wall time (0 = none)")->capture_default_str();
  t->add_option("--seed", o->seed, "Seed")->capture_default_str();
  t->add_flag("--quiet", *quiet, "No progress bar");
  t->add_flag("--resume", *resume, "Continue the run in --out from its checkpoint (after a kill)");
  t->callback([=] {
    const auto s = train::runSpeakerTraining(train::loadWorld(*w), *o, *trainFile, *val, *out, !*quiet, *resume);
    if (ranks().rank != 0) return;  // mpirun: rank 0 speaks for the job
    std::printf("trained %d iterations in %.1f s; best val BLEU %.3f at iteration %d; speaker: %s/best.pt\n",
                s.iterations, s.seconds, s.bestBleu, s.bestIteration, out->c_str());
  });
}

void addSpeakerEval(CLI::App* cmd) {
  auto* e = cmd->add_subcommand("eval", "BLEU-4 of a speaker's instructions against a task file's");
  auto w = std::make_shared<WorldOptions>();
  auto file = std::make_shared<std::string>();
  auto tasksFile = std::make_shared<std::string>();
  addWorldOptions(e, *w, false);  // the speaker reads feature stores
  e->add_option("--speaker", *file, "Speaker file")->required();
  e->add_option("--tasks", *tasksFile, "R2R task file")->required();
  e->callback([=] {
    World world = loadWorld(*w);
    auto s = loadMatchingSpeaker(*file, world);
    const auto tasks = tasks::TaskSet::load(*tasksFile, world.world.graphs.get());
    std::printf("BLEU-4 %.4f on %zu paths of %s\n", train::speakerBleu(s.speaker, world.world, tasks, world.vocab),
                tasks.tasks().size(), tasksFile->c_str());
  });
}

void addSpeakerDescribe(CLI::App* cmd) {
  auto* d = cmd->add_subcommand("describe", "Write a task file whose instructions are the speaker's (one per path)");
  auto w = std::make_shared<WorldOptions>();
  auto file = std::make_shared<std::string>();
  auto tasksFile = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  addWorldOptions(d, *w, false);  // the speaker reads feature stores
  d->add_option("--speaker", *file, "Speaker file")->required();
  d->add_option("--tasks", *tasksFile, "R2R task file of the paths (their instructions are ignored)")->required();
  d->add_option("--out", *out, "R2R task file to write")->required();
  d->callback([=] {
    World world = loadWorld(*w);
    auto s = loadMatchingSpeaker(*file, world);
    const auto tasks = tasks::TaskSet::load(*tasksFile, world.world.graphs.get());
    const auto described = train::describedTasks(s.speaker, world.world, tasks, world.vocab);
    described.save(*out);
    std::printf("%zu paths described -> %s\n", described.tasks().size(), out->c_str());
  });
}

}  // namespace

void addSpeakerCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("speaker", "The speaker: instructions for paths (pre-exploration), BLEU");
  cmd->require_subcommand(1);
  addSpeakerTrain(cmd);
  addSpeakerEval(cmd);
  addSpeakerDescribe(cmd);
}

}  // namespace justask::app
