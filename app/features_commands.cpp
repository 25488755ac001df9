// `justask features --dataset DIR --model M.onnx --out STORE`: CNN features of the 36 views of
// every viewpoint of a dataset (resumable), and `justask features convert`: feature stores
// between the R2R TSV and HDF5 layouts.

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/ranks.h"
#include "justask/core/string_util.h"
#include "justask/core/timer.h"
#include "justask/features/feature_store.h"
#include "justask/features/precompute.h"

namespace justask::app {

namespace {

struct FeaturesArgs {
  features::PrecomputeOptions o;
  std::string scans, split, backend = "auto", mean, std;
  bool half = false, bgr = false, rgb = false;
  int resize = -1, crop = -1;
  float scale = -1;
};

std::array<float, 3> parseTriple(const std::string& s, const char* option) {
  const auto parts = splitList(s);
  std::array<float, 3> v{};
  if (parts.size() != 3) throw InvalidArgument(std::string(option) + " takes three comma-separated numbers, got '" + s + "'");
  for (size_t i = 0; i < 3; ++i) {
    try {
      size_t used = 0;
      v[i] = std::stof(parts[i], &used);
      if (used != parts[i].size()) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw InvalidArgument(std::string(option) + ": '" + parts[i] + "' is not a number");
    }
  }
  return v;
}

/// The precompute's options from the flags: scans or splits, renderer, precision, and the
/// preprocessing given here over the model's sidecar JSON (or the defaults).
features::PrecomputeOptions precomputeOptions(const FeaturesArgs& a) {
  features::PrecomputeOptions o = a.o;
  if (o.dataset.empty() || o.out.empty()) throw InvalidArgument("features: give --dataset and --out (or a subcommand: convert)");
  if (!a.scans.empty() && !a.split.empty()) throw InvalidArgument("features: give --scans or --split, not both");
  if (!a.scans.empty()) o.scans = splitList(a.scans);
  if (!a.split.empty()) o.scans = features::datasetSplitScans(o.dataset, splitList(a.split));
  o.backend = renderer::parseBackend(a.backend);
  o.precision = a.half ? features::Precision::Float16 : features::Precision::Float32;
  const bool anyPre = a.resize >= 0 || a.crop >= 0 || a.bgr || a.rgb || !a.mean.empty() || !a.std.empty() || a.scale >= 0;
  if (a.bgr && a.rgb) throw InvalidArgument("features: give --bgr or --rgb, not both");
  if (!anyPre) return o;
  features::Preprocess p = features::modelExtractorOptions(o.model.empty() ? features::defaultCnnPath() : o.model).pre;
  if (a.resize >= 0) p.resize = a.resize;
  if (a.crop >= 0) p.crop = a.crop;
  if (a.bgr) p.bgr = true;
  if (a.rgb) p.bgr = false;
  if (!a.mean.empty()) p.mean = parseTriple(a.mean, "--mean");
  if (!a.std.empty()) p.std = parseTriple(a.std, "--std");
  if (a.scale >= 0) p.scale = a.scale;
  o.pre = p;
  return o;
}

void runFeatures(const FeaturesArgs& a) {
  const features::PrecomputeOptions o = precomputeOptions(a);
  const features::PrecomputeResult r = features::precomputeFeatures(o);
  if (ranks().rank != 0) return;  // rank 0 speaks for the job
  if (r.alreadyDone) {
    std::printf("%s is there, made with this model and these settings: nothing to do (remove it to recompute)\n", o.out.c_str());
    return;
  }
  if (!r.complete) {
    std::printf("stopped after %zu new viewpoints (%zu of %zu done); rerun to continue\n", r.computed,
                r.computed + r.resumed, r.viewpoints);
    return;
  }
  const std::string by = r.ranks > 1 ? " by " + std::to_string(r.ranks) + " ranks" : "";
  std::printf("%zu viewpoints x 36 x %d -> %s: %zu computed%s, %zu resumed from the work log%s in %.1f s", r.viewpoints,
              r.dim, o.out.c_str(), r.computedByAll, by.c_str(), r.resumed,
              r.droppedBytes ? " (a torn record dropped)" : "", r.seconds);
  if (r.computedByAll > 0) {
    std::printf(" (%.1f viewpoints/s; rank 0: rendering %.1f s with %s, CNN %.1f s)", double(r.computedByAll) / r.seconds,
                r.renderSeconds, r.rendererDescription.c_str(), r.cnnSeconds);
  }
  std::printf("; model %s\n", r.model.c_str());
}

CLI::App* addConvert(CLI::App* cmd) {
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
  return conv;
}

}  // namespace

void addFeaturesCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "features",
      "CNN features of every viewpoint of a dataset (36 views; resumable) into an R2R TSV or HDF5 store; "
      "`features convert` converts stores");
  auto a = std::make_shared<FeaturesArgs>();
  cmd->add_option("--dataset", a->o.dataset, "Dataset folder (scans/, connectivity/) made by `justask dataset generate`");
  cmd->add_option("--model", a->o.model, "ONNX model (or Caffe prototxt); default: the shipped default CNN");
  cmd->add_option("--weights", a->o.weights, "Caffe weights (.caffemodel) for a prototxt model");
  cmd->add_option("--out", a->o.out, "Store to write: .tsv (R2R layout), .h5 or .hdf5");
  cmd->add_option("--scans", a->scans, "Comma-separated scans (default: connectivity/scans.txt)");
  cmd->add_option("--split", a->split, "Only the scans of these splits, e.g. val_unseen,test (tasks/R2R_<split>.json)");
  cmd->add_option("--width", a->o.width, "Rendered view width, pixels")->capture_default_str();
  cmd->add_option("--height", a->o.height, "Rendered view height, pixels")->capture_default_str();
  cmd->add_option("--vfov", a->o.vfovDeg, "Vertical field of view, degrees")->capture_default_str();
  cmd->add_option("--output-layer", a->o.outputLayer, "Output layer or tensor (default: the sidecar's or the net's)");
  cmd->add_option("--resize", a->resize, "Preprocessing: shorter side after resizing, 0 = none (default: the model's)");
  cmd->add_option("--crop", a->crop, "Preprocessing: centre crop side, 0 = none (default: the model's)");
  cmd->add_flag("--bgr", a->bgr, "Preprocessing: feed BGR (Caffe models)");
  cmd->add_flag("--rgb", a->rgb, "Preprocessing: feed RGB");
  cmd->add_option("--mean", a->mean, "Preprocessing: per-channel mean 'a,b,c' in the fed channel order");
  cmd->add_option("--std", a->std, "Preprocessing: per-channel std 'a,b,c'");
  cmd->add_option("--scale", a->scale, "Preprocessing: pixel scale before the mean (1/255 torchvision, 1 Caffe)");
  cmd->add_option("--batch", a->o.batch, "Images per CNN forward pass")->capture_default_str();
  cmd->add_option("--threads", a->o.threads, "OpenCV threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--render-threads", a->o.renderThreads, "Embree threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--backend", a->backend, "Renderer: auto, osmesa, egl or embree")->capture_default_str();
  cmd->add_flag("--float16", a->half, "HDF5 store in float16");
  cmd->add_flag("--no-progress", [a](int64_t) { a->o.progress = false; }, "No progress bar");
  // For tests: stop after N new viewpoints, leaving the work log as a killed run would.
  cmd->add_option("--stop-after", a->o.stopAfter)->group("");

  auto* conv = addConvert(cmd);
  cmd->callback([a, conv] {
    // `features convert` has its own callback; this one computes features.
    if (!conv->parsed()) runFeatures(*a);
  });
}

}  // namespace justask::app
