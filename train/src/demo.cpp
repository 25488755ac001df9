// The main job (train/demo.h) on the embedded default, the procedural houses. Builds the
// default dataset once (resumable, reused afterwards), plays a scripted episode through the
// simulator, runs the baseline agents on the unseen houses and scores them, renders views and
// the asking snapshot, computes the default CNN's features, and runs the default agents (base,
// MC, ASA) with the simulated oracle, a snapshot per question, the experiments and the report.

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "demo_agents.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/features/precompute.h"
#include "justask/features/render_dataset.h"
#include "justask/navgraph/candidates.h"
#include "justask/navgraph/graph_stats.h"
#include "justask/navgraph/sim_script.h"
#include "justask/navgraph/simulator.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/renderer.h"
#include "justask/renderer/snapshot.h"
#include "justask/scene/mesh_io.h"
#include "justask/tasks/baselines.h"
#include "justask/tasks/dataset.h"
#include "justask/tasks/metrics.h"
#include "justask/train/demo.h"
#include "justask/train/question_snapshots.h"

namespace justask::train {

using namespace justask::navgraph;
using namespace justask::tasks;

void runDemo(const DemoOptions& d) {
  if (d.houses < 3) throw InvalidArgument("--houses must be at least 3, got " + std::to_string(d.houses));
  const std::string data = joinPath(d.out, "dataset");
  std::cout << "== 1. procedural dataset -> " << data << " (built once, then reused)\n";
  DatasetOptions o;
  o.out = data;
  o.seed = d.seed;
  o.unseenHouses = std::max(2, (d.houses + 2) / 5);
  o.trainHouses = d.houses - o.unseenHouses;
  o.pathsPerHouse = d.paths;
  std::cout << formatDatasetSummary(generateDataset(o));

  // From here on everything reads the files back, as a user's run would.
  const std::string conn = joinPath(data, "connectivity");
  auto graphs = std::make_shared<const NavGraphSet>(NavGraphSet::load(conn));
  const std::string split = joinPath(data, "tasks/R2R_val_unseen.json");
  const TaskSet tasks = TaskSet::load(split, graphs.get());

  std::cout << "== 2. simulator: one scripted episode (justask sim)\n";
  const auto& first = tasks.tasks().front();
  std::ostringstream script;
  script << "{\"mode\":\"discrete\",\"scan\":\"" << first.scan << "\",\"viewpoint\":\"" << first.path[0]
         << "\",\"heading\":" << first.heading
         << ",\"elevation\":0,\"actions\":[{\"index\":0,\"heading\":1,\"elevation\":0}]}\n";
  std::istringstream in(script.str());
  std::ostringstream states;
  runSimScript(graphs, in, "<demo script>", states, CameraConfig{});
  std::cout << states.str();
  std::cout << "   instruction: " << first.instructions.front() << "\n";

  std::cout << "== 3. baseline agents on val_unseen (" << tasks.episodes().size()
            << " episodes; justask baseline / justask eval)\n";
  std::printf("   %-9s %7s %7s %7s %7s %7s %7s %7s\n", "agent", "NE", "SR", "OSR", "TL", "SPL", "nDTW", "steps");
  Evaluator ev(*graphs, tasks);
  for (const char* name : {"shortest", "random", "stop"}) {
    const auto trajs = runBaseline(parseBaselineAgent(name), graphs, tasks, d.seed);
    const std::string file = joinPath(d.out, std::string("trajectories/") + name + ".json");
    writeTrajectories(file, trajs);
    const auto scores = ev.scoreFile(file);
    const auto m = Evaluator::summarize(scores);
    writeFileAtomic(joinPath(d.out, std::string("results/") + name + ".json"), scoresToJson(m, scores));
    std::printf("   %-9s %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.2f\n", name, m.navError, m.successRate,
                m.oracleSuccessRate, m.length, m.spl, m.ndtw, m.steps);
  }

  std::cout << "== 4. rendering the first episode's start (justask render) and the asking snapshot\n";
  {
    using namespace justask::renderer;
    auto mesh = scene::loadScene(joinPath(data, "scans/" + first.scan + "/" + first.scan + ".glb"));
    auto r = createRenderer(BackendRequest{});
    r->setScene(mesh);
    const Viewpoint& vp = graphs->get(first.scan).viewpoint(graphs->get(first.scan).index(first.path[0]));
    const std::string dir = joinPath(d.out, "renders");
    RenderSettings s;
    const auto views = renderDiscretizedViews(*r, vp.position, s);
    for (size_t i = 0; i < views.size(); ++i) {
      writeImage(joinPath(dir, vp.id + "_" + std::to_string(i) + ".jpg"), views[i].rgb);
    }
    const Frame pano = renderEquirect(*r, vp.position, 2048, 1024, s);
    writeImage(joinPath(dir, vp.id + "_equirect.jpg"), pano.rgb);
    // What a person sees when the agent asks at the start: every candidate of the start,
    // numbered, in the panoramic strip above the view (features::renderSnapshotFile).
    const auto& g = graphs->get(first.scan);
    const int vpIndex = g.index(first.path[0]);
    const std::string snap = features::renderSnapshotFile(*r, mesh, g, vpIndex, first.heading, s, {}, dir);
    std::cout << "   " << r->description() << ": 36 views, an equirect and the asking snapshot with "
              << CandidateIndex::compute(g, vpIndex, 0, CameraConfig{}).size() << " candidate(s) -> " << dir << " (" << snap.substr(dir.size() + 1) << ")\n";
  }
  // ---- features step (issue 5): the default CNN on the unseen houses ----
  std::cout << "== 5. features of the unseen houses with the default CNN (justask features)\n";
  {
    features::PrecomputeOptions fo;
    fo.dataset = data;
    fo.out = joinPath(d.out, "features/default_cnn_unseen.h5");
    fo.scans = features::datasetSplitScans(data, std::vector<std::string>{"val_unseen", "test"});
    fo.width = fo.height = 224;  // the default CNN's input; 640x480 gives the same field after its crop
    fo.replaceStale = true;      // features of an earlier default CNN are computed again
    const features::PrecomputeResult fr = features::precomputeFeatures(fo);
    if (fr.alreadyDone) {
      std::cout << "   " << fo.out << " already there (reused)\n";
    } else {
      std::printf("   %zu viewpoints of %zu houses x 36 views x %d -> %s in %.1f s (%s)\n", fr.viewpoints,
                  fo.scans.size(), fr.dim, fo.out.c_str(), fr.seconds, fr.model.c_str());
    }
  }
  // ---- end of the features step ----
  DemoAgentOptions ao;
  ao.dataset = data;
  ao.out = d.out;
  ao.unseenFeatures = joinPath(d.out, "features/default_cnn_unseen.h5");
  ao.retrain = d.retrain;
  ao.seed = d.seed;
  runDemoAgents(ao);
  // The asking web app on the same dataset and agents: a person answers instead of the oracle.
  const std::string agents = d.retrain ? joinPath(d.out, "agents") : shippedAgentsDir();
  std::cout << "== the asking web app: a person answers the agents' questions in a browser\n"
            << "   justask serve --dataset " << data << " --agent " << joinPath(agents, "procedural_asa.pt")
            << " --base-agent " << joinPath(agents, "procedural_base.pt") << " --features " << ao.unseenFeatures
            << " --state " << joinPath(d.out, "serve") << "\n"
            << "   (prints http://127.0.0.1:8080/?token=...; open it in a browser; docs/SERVE.md)\n";
  std::cout << "done: files under " << d.out << "\n";
}

}  // namespace justask::train
