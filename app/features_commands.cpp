// `justask features convert`: feature stores between the R2R TSV and HDF5 layouts.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "justask/core/timer.h"
#include "justask/features/feature_store.h"

namespace justask::app {

void addFeaturesCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("features", "Image feature stores (R2R TSV, HDF5)");
  cmd->require_subcommand(1);
  auto* conv = cmd->add_subcommand("convert", "Convert a feature store: .tsv <-> .h5 / .hdf5");
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto half = std::make_shared<bool>(false);
  conv->add_option("--in", *in, "Store to read (.tsv, .h5, .hdf5)")->required();
  conv->add_option("--out", *out, "Store to write (.tsv, .h5, .hdf5)")->required();
  conv->add_flag("--float16", *half, "HDF5 output in float16");
  conv->callback([=] {
    Stopwatch clock;
    const features::FeatureStore store = features::loadFeatureStore(*in);
    features::saveFeatureStore(store, *out, *half ? features::Precision::Float16 : features::Precision::Float32);
    std::printf("converted %zu viewpoints x 36 x %d from %s to %s in %.1f s\n", store.size(), store.dim(),
                in->c_str(), out->c_str(), clock.seconds());
  });
}

}  // namespace justask::app
