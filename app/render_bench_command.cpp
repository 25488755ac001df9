// `justask bench render`: views/s per rendering backend (bench/render_bench.h).

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "justask/bench/render_bench.h"
#include "justask/core/error.h"

namespace justask::app {

void addRenderBenchCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "render", "Rendering views/s per backend: 224x224 and 640x480, a procedural house and a 1M+ triangle scene");
  auto opts = std::make_shared<bench::RenderBenchOptions>();
  auto backends = std::make_shared<std::string>("embree,osmesa,egl");
  auto json = std::make_shared<std::string>();
  cmd->add_option("--backends", *backends, "Comma-separated backends to measure (embree, osmesa, egl)")
      ->capture_default_str();
  cmd->add_option("--seconds", opts->seconds, "Measuring time per figure")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Procedural house seed")->capture_default_str();
  cmd->add_option("--threads", opts->threads, "Embree worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--json", *json, "Write the figures as JSON");
  cmd->callback([=] {
    if (!(opts->seconds > 0)) throw InvalidArgument("--seconds must be positive");
    opts->backends.clear();
    std::stringstream ss(*backends);
    std::string name;
    while (std::getline(ss, name, ',')) {
      if (name.empty()) continue;
      const renderer::Backend b = renderer::parseBackend(name);
      if (b == renderer::Backend::Auto) throw InvalidArgument("--backends: name the backends (auto is not measured)");
      opts->backends.push_back(b);
    }
    if (opts->backends.empty()) throw InvalidArgument("--backends: no backend given");
    const BenchReport r = bench::runRenderBench(*opts);
    r.print(std::cout);
    if (!json->empty()) r.writeJson(*json);
  });
}

}  // namespace justask::app
