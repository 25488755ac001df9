#include "justask/train/cnn_train.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "justask/agent/cnn_module.h"
#include "justask/agent/compute_threads.h"
#include "justask/agent/onnx_export.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/progress.h"
#include "justask/core/ranks.h"
#include "justask/core/timer.h"
#include "justask/features/precompute.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/mpcat40.h"
#include "data_parallel.h"
#include "run_state.h"

namespace justask::train {

namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
/// Room classes: the Matterport region codes (docs/CONVENTIONS.md), '-' = no label.
const std::string kRoomCodes = "abcdefghijklmnoprstuvwxyzBCDSZ-";
constexpr int kCategories = 40;  // mpcat40 1..40 (0 void and 41 unlabeled are not targets)
const float kMean[3] = {0.485f, 0.456f, 0.406f};
const float kStd[3] = {0.229f, 0.224f, 0.225f};

struct Views {
  int size = 0;
  std::vector<uint8_t> pixels;   // N x S x S x 3
  std::vector<int64_t> room;     // N
  std::vector<float> objects;    // N x kCategories
  size_t count() const { return room.size(); }
};

int roomClass(char code) {
  const size_t i = kRoomCodes.find(code);
  return int(i == std::string::npos ? kRoomCodes.size() - 1 : i);
}

/// The room whose floor box holds the camera, -1 if none.
int cameraRoom(const scene::Scene& sc, double x, double y, double z) {
  for (const auto& r : sc.rooms) {
    if (r.box.empty()) continue;
    if (x >= r.box.min.x() && x <= r.box.max.x() && y >= r.box.min.y() && y <= r.box.max.y() && z >= r.box.min.z() - 0.1 &&
        z <= r.box.max.z() + 0.1)
      return r.index;
  }
  return -1;
}

/// Every rank's views appended in rank order (the ranks rendered consecutive slices of the
/// viewpoints: the result is one process's list). One process: nothing.
void gatherViews(Views& v) {
  if (ranks().size == 1) return;
  const uint64_t n = v.count();
  std::string mine(sizeof n, '\0');
  std::memcpy(mine.data(), &n, sizeof n);
  mine.append(reinterpret_cast<const char*>(v.pixels.data()), v.pixels.size());
  mine.append(reinterpret_cast<const char*>(v.room.data()), v.room.size() * sizeof(int64_t));
  mine.append(reinterpret_cast<const char*>(v.objects.data()), v.objects.size() * sizeof(float));
  v.pixels.clear();
  v.room.clear();
  v.objects.clear();
  const size_t img = size_t(v.size) * size_t(v.size) * 3;
  for (const std::string& part : allGather(mine)) {
    uint64_t k = 0;
    std::memcpy(&k, part.data(), sizeof k);
    const char* at = part.data() + sizeof k;
    v.pixels.insert(v.pixels.end(), at, at + k * img);
    at += k * img;
    const size_t room0 = v.room.size(), obj0 = v.objects.size();
    v.room.resize(room0 + k);
    std::memcpy(v.room.data() + room0, at, k * sizeof(int64_t));
    at += k * sizeof(int64_t);
    v.objects.resize(obj0 + k * kCategories);
    std::memcpy(v.objects.data() + obj0, at, k * kCategories * sizeof(float));
  }
}

/// Renders `perViewpoint` seeded views of every viewpoint of the scans, with their targets.
/// Under mpirun each rank renders a consecutive slice of the viewpoints (the draws of the views
/// made for all of them, as by one process) and every rank then holds all views.
Views renderViews(const std::string& dataset, const std::vector<std::string>& scans, const CnnTrainOptions& o,
                  uint64_t seed, const std::string& label) {
  Views v;
  v.size = o.size;
  renderer::RenderSettings rs;
  rs.width = rs.height = o.size;
  rs.vfov = o.vfovDeg * kPi / 180.0;
  rs.semantic = true;
  rs.validate();
  std::unique_ptr<renderer::Renderer> rend;
  std::mt19937_64 rng(seed);
  const size_t px = size_t(o.size) * size_t(o.size);
  const size_t minPixels = size_t(std::ceil(o.visibleFraction * double(px)));
  std::vector<std::shared_ptr<const navgraph::NavGraph>> graphs;
  size_t total = 0;
  for (const auto& s : scans) {
    graphs.push_back(navgraph::NavGraph::loadFile(joinPath(dataset, "connectivity/" + s + "_connectivity.json"), s));
    size_t n = size_t(graphs.back()->size());
    if (o.maxViewpointsPerScan > 0) n = std::min(n, o.maxViewpointsPerScan);
    total += n;
  }
  const auto [first, last] = rankSlice(total);
  const bool rank0 = ranks().rank == 0;
  ProgressBar bar(label + ": render " + std::to_string(total) + " viewpoints" +
                      (ranks().size > 1 ? " (" + std::to_string(ranks().size) + " ranks)" : std::string()),
                  total, o.progress && rank0);
  RankProgress shared;
  std::exception_ptr failure;
  try {
    size_t at = 0;  // viewpoints of earlier scans
    for (size_t si = 0; si < scans.size(); ++si) {
      const auto& g = *graphs[si];
      int n = g.size();
      if (o.maxViewpointsPerScan > 0) n = std::min(n, int(o.maxViewpointsPerScan));
      std::shared_ptr<const scene::Scene> sc;
      for (int i = 0; i < n; ++i, ++at) {
        std::vector<int> idx(36);
        for (int k = 0; k < 36; ++k) idx[size_t(k)] = k;
        std::shuffle(idx.begin(), idx.end(), rng);
        if (at < first || at >= last) continue;
        if (!sc) {
          const std::string mesh = joinPath(dataset, "scans/" + scans[si] + "/" + scans[si] + ".glb");
          if (!fs::exists(mesh)) throw IoError(mesh + ": mesh of scan '" + scans[si] + "' not found");
          sc = scene::loadScene(mesh);
          if (!rend) rend = renderer::createRenderer(renderer::BackendRequest{});
          rend->setScene(sc);
        }
        const auto& vp = g.viewpoint(i);
        const auto all = renderer::discretizedViewPoses(vp.position);
        std::vector<renderer::CameraPose> poses;
        for (int k = 0; k < std::min(36, o.viewsPerViewpoint); ++k) poses.push_back(all[size_t(idx[size_t(k)])]);
        const auto frames = rend->renderMany(poses, rs);
        const int camRoom = cameraRoom(*sc, vp.position.x(), vp.position.y(), vp.position.z());
        for (const auto& f : frames) {
          v.pixels.insert(v.pixels.end(), f.rgb.data.begin(), f.rgb.data.end());
          std::vector<size_t> catCount(scene::kMpcat40Count, 0);
          std::map<int, size_t> roomCount;
          for (size_t p = 0; p < px; ++p) {
            const int c = f.labels.category[p];
            if (c >= 0 && c < scene::kMpcat40Count) ++catCount[size_t(c)];
            const int inst = f.labels.instance[p];
            if (inst >= 0 && inst < int(sc->objects.size()) && sc->objects[size_t(inst)].room >= 0)
              ++roomCount[sc->objects[size_t(inst)].room];
          }
          int room = camRoom;
          size_t best = 0;
          for (const auto& [r, cnt] : roomCount) {
            if (cnt > best) best = cnt, room = r;
          }
          char code = '-';
          if (room >= 0 && room < int(sc->rooms.size())) code = sc->rooms[size_t(room)].code;
          v.room.push_back(roomClass(code));
          for (int c = 1; c <= kCategories; ++c) v.objects.push_back(catCount[size_t(c)] >= minPixels ? 1.0f : 0.0f);
        }
        shared.add(1);
        if (rank0) bar.update(size_t(shared.total()));
      }
    }
  } catch (...) {
    failure = std::current_exception();
  }
  agreeOnOutcome("cnn train", failure);
  shared.finish();
  bar.update(size_t(shared.total()));
  bar.finish();
  gatherViews(v);
  return v;
}

/// Images [from, from + n) as a normalised float tensor [n, 3, S, S].
torch::Tensor batchTensor(const Views& v, const std::vector<int64_t>& order, size_t from, size_t n) {
  const size_t img = size_t(v.size) * size_t(v.size) * 3;
  torch::Tensor u8 = torch::empty({int64_t(n), v.size, v.size, 3}, torch::kUInt8);
  uint8_t* dst = u8.data_ptr<uint8_t>();
  for (size_t i = 0; i < n; ++i) std::memcpy(dst + i * img, v.pixels.data() + size_t(order[from + i]) * img, img);
  torch::Tensor x = u8.permute({0, 3, 1, 2}).to(torch::kFloat).div_(255.0);
  const torch::Tensor mean = torch::tensor({kMean[0], kMean[1], kMean[2]}).view({1, 3, 1, 1});
  const torch::Tensor std = torch::tensor({kStd[0], kStd[1], kStd[2]}).view({1, 3, 1, 1});
  return ((x - mean) / std).contiguous();
}

struct Scores {
  double roomAccuracy = 0, microF1 = 0, labelAccuracy = 0;
};

/// Scores on the first `limit` images (0 = all). Under mpirun each rank scores a slice and the
/// counts are summed (collective).
Scores evaluate(agent::DefaultCnn& net, const Views& v, size_t limit = 0) {
  net->eval();
  torch::NoGradGuard nograd;
  const size_t count = limit ? std::min(limit, v.count()) : v.count();
  const auto [first, last] = rankSlice(count);
  std::vector<int64_t> order(count);
  for (size_t i = 0; i < order.size(); ++i) order[i] = int64_t(i);
  // correct, true / false positives, false negatives, agreeing labels
  double n[5] = {0, 0, 0, 0, 0};
  for (size_t from = first; from < last; from += 128) {
    const size_t k = std::min<size_t>(128, last - from);
    auto [f, room, cats] = net->forward(batchTensor(v, order, from, k));
    const torch::Tensor predC = room.argmax(1).to(torch::kLong).contiguous();
    const torch::Tensor onC = cats.gt(0.0).to(torch::kUInt8).contiguous();
    const int64_t* pr = predC.data_ptr<int64_t>();
    const uint8_t* onP = onC.data_ptr<uint8_t>();
    for (size_t i = 0; i < k; ++i) {
      if (pr[i] == v.room[from + i]) ++n[0];
      for (int c = 0; c < kCategories; ++c) {
        const bool p = onP[i * kCategories + size_t(c)] != 0;
        const bool t = v.objects[(from + i) * kCategories + size_t(c)] > 0.5f;
        n[1] += p && t;
        n[2] += p && !t;
        n[3] += !p && t;
        n[4] += p == t;
      }
    }
  }
  allReduceSum(n, 5);
  const double tp = n[1], fp = n[2], fn = n[3];
  Scores s;
  s.roomAccuracy = count ? n[0] / double(count) : 0;
  s.microF1 = tp > 0 ? 2.0 * tp / (2 * tp + fp + fn) : 0;
  s.labelAccuracy = count ? n[4] / double(count * kCategories) : 0;
  return s;
}

}  // namespace

std::string cnnCheckpointPath(const std::string& out) {
  const bool onnx = out.size() > 5 && out.compare(out.size() - 5, 5, ".onnx") == 0;
  return (onnx ? out.substr(0, out.size() - 5) : out) + ".checkpoint.pt";
}

CnnTrainResult trainDefaultCnn(const CnnTrainOptions& o) {
  Stopwatch total;
  if (o.out.size() < 6 || o.out.substr(o.out.size() - 5) != ".onnx")
    throw InvalidArgument("cnn train: --out must end in .onnx, got '" + o.out + "'");
  if (o.viewsPerViewpoint < 1 || o.viewsPerViewpoint > 36)
    throw InvalidArgument("cnn train: --views must be in [1, 36], got " + std::to_string(o.viewsPerViewpoint));
  if (o.epochs < 1 || o.batch < 2) throw InvalidArgument("cnn train: --epochs >= 1 and --batch >= 2 required");
  if (o.size < 32) throw InvalidArgument("cnn train: --size must be at least 32");
  if (o.trainCrop < 0 || o.trainCrop > o.size)
    throw InvalidArgument("cnn train: --crop must be in [0, size], got " + std::to_string(o.trainCrop));
  requireBatchSplits("cnn train", o.batch);
  const RankInfo rk = ranks();
  const bool writer = rk.rank == 0;  // mpirun: rank 0 writes the checkpoints and the model
  requireSameSettings("cnn train", o.command + "\nsize " + std::to_string(o.size) + " vfov " + std::to_string(o.vfovDeg) +
                                       " visible " + std::to_string(o.visibleFraction) + " weight decay " +
                                       std::to_string(o.weightDecay) + " resume " + std::to_string(o.resume) + "\n");
  agent::setComputeThreads(o.threads);
  torch::manual_seed(o.seed);
  if (writer) removeStaleTemporaries(fs::path(o.out).parent_path().string());  // a killed run's

  const std::vector<std::string> trainScans = features::datasetSplitScans(o.dataset, "train");
  std::vector<std::string> testScans = features::datasetSplitScans(o.dataset, "val_unseen");
  for (const auto& s : features::datasetSplitScans(o.dataset, "test"))
    if (std::find(testScans.begin(), testScans.end(), s) == testScans.end()) testScans.push_back(s);
  for (const auto& s : testScans)
    if (std::find(trainScans.begin(), trainScans.end(), s) != trainScans.end())
      throw InvalidArgument("cnn train: scan '" + s + "' is in both the training and the unseen splits");

  CnnTrainResult r;
  Stopwatch clock;
  const Views train = renderViews(o.dataset, trainScans, o, o.seed, "train houses");
  const Views test = renderViews(o.dataset, testScans, o, o.seed + 1000003, "unseen houses");
  r.renderSeconds = clock.seconds();
  r.trainImages = train.count();
  r.testImages = test.count();
  r.trainScans = int(trainScans.size());
  r.testScans = int(testScans.size());
  if (train.count() < size_t(o.batch)) throw InvalidArgument("cnn train: fewer training images than one batch");

  // Majority baseline: the most frequent training room type, on the unseen houses.
  {
    std::vector<size_t> counts(kRoomCodes.size(), 0);
    for (auto c : train.room) ++counts[size_t(c)];
    const int64_t major = int64_t(std::max_element(counts.begin(), counts.end()) - counts.begin());
    size_t hit = 0;
    for (auto c : test.room) hit += c == major;
    r.roomMajorityBaseline = test.count() ? double(hit) / double(test.count()) : 0;
  }

  agent::DefaultCnn net(agent::DefaultCnnLayout{}, int(kRoomCodes.size()), kCategories);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr).weight_decay(o.weightDecay));
  const size_t stepsPerEpoch = train.count() / size_t(o.batch);
  const size_t steps = stepsPerEpoch * size_t(o.epochs);
  std::mt19937_64 rng(o.seed * 7 + 1);
  // The per-epoch checkpoint: weights, Adam's state, the RNGs and what the run has done, so a
  // resumed run goes on where the last finished epoch left it (the same bytes in the end).
  const std::string ckpt = cnnCheckpointPath(o.out);
  const nlohmann::json settings = {{"dataset", o.dataset}, {"views", o.viewsPerViewpoint}, {"epochs", o.epochs},
                                   {"batch", o.batch},     {"lr", o.lr},                  {"weight_decay", o.weightDecay},
                                   {"seed", o.seed},       {"visible", o.visibleFraction}, {"size", o.size},
                                   {"crop", o.trainCrop},  {"vfov", o.vfovDeg},
                                   {"max_viewpoints", o.maxViewpointsPerScan}};
  int firstEpoch = 0;
  double lossSum = 0, secondsBefore = 0;
  std::vector<double> epochLosses;  // each finished epoch's mean loss
  if (o.resume) {
    const nlohmann::json st = readCheckpointState(ckpt, "net");
    if (st.value("settings", nlohmann::json()) != settings)
      throw InvalidArgument("cnn train --resume: " + ckpt + " was written with other settings (" +
                            st.value("settings", nlohmann::json()).dump() + "); remove it to start over");
    restoreCheckpoint(ckpt, "net", *net, opt);  // every rank reads it
    try {
      firstEpoch = st.at("epoch").get<int>();
      lossSum = st.at("loss_sum").get<double>();
      secondsBefore = st.at("train_seconds").get<double>();
      epochLosses = st.value("epoch_losses", std::vector<double>());
      setRngState(rng, st.at("rng").get<std::string>());
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(ckpt, "state", e.what());
    }
  }
  broadcastModule(*net);
  clock.reset();
  ProgressBar bar("train default CNN: " + std::to_string(o.epochs) + " epochs x " + std::to_string(stepsPerEpoch) +
                      " steps" + (rk.size > 1 ? " (" + std::to_string(rk.size) + " ranks)" : std::string()),
                  steps, o.progress && writer);
  // mpirun: each rank takes its rows of every batch (drawn the same on every rank); the loss is
  // its rows' share of the whole batch's mean, the gradients summed, batch norm synchronised.
  const auto [rowFrom, rowTo] = rankSlice(size_t(o.batch));
  const int rows = int(rowTo - rowFrom);
  size_t step = size_t(firstEpoch) * stepsPerEpoch;
  bar.resumeAt(step);
  for (int e = firstEpoch; e < o.epochs; ++e) {
    net->train();
    std::vector<int64_t> order(train.count());
    for (size_t i = 0; i < order.size(); ++i) order[i] = int64_t(i);
    std::shuffle(order.begin(), order.end(), rng);
    lossSum = 0;
    for (size_t b = 0; b < stepsPerEpoch; ++b, ++step) {
      const double lr = o.lr * 0.5 * (1.0 + std::cos(kPi * double(step) / double(steps)));
      for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
      const size_t from = b * size_t(o.batch);
      torch::Tensor x = batchTensor(train, order, from + rowFrom, size_t(rows));
      // Horizontal flips of the batch's first half (room and object targets do not change).
      const int64_t flipped = std::clamp<int64_t>(o.batch / 2 - int64_t(rowFrom), 0, rows);
      if (flipped > 0) x.slice(0, 0, flipped) = x.slice(0, 0, flipped).flip({3});
      // Random crops: a quarter to half the cost per image; the net is fully convolutional
      // with a global pool, so it runs on whole views afterwards. Every rank draws the whole
      // batch's offsets.
      if (o.trainCrop > 0 && o.trainCrop < o.size) {
        std::uniform_int_distribution<int> off(0, o.size - o.trainCrop);
        std::vector<torch::Tensor> crops;
        for (int i = 0; i < o.batch; ++i) {
          const int y0 = off(rng), x0 = off(rng);
          if (size_t(i) < rowFrom || size_t(i) >= rowTo) continue;
          crops.push_back(x[i - int(rowFrom)].slice(1, y0, y0 + o.trainCrop).slice(2, x0, x0 + o.trainCrop));
        }
        x = torch::stack(crops).contiguous();
      }
      std::vector<int64_t> rooms(static_cast<size_t>(rows));
      std::vector<float> objs(static_cast<size_t>(rows) * kCategories);
      for (int i = 0; i < rows; ++i) {
        const size_t k = size_t(order[from + rowFrom + size_t(i)]);
        rooms[size_t(i)] = train.room[k];
        std::copy_n(train.objects.begin() + long(k * kCategories), kCategories, objs.begin() + long(size_t(i) * kCategories));
      }
      const torch::Tensor roomT = torch::tensor(rooms, torch::kLong);
      const torch::Tensor objT = torch::from_blob(objs.data(), {rows, kCategories}, torch::kFloat).clone();
      auto [f, roomLogits, catLogits] = net->forward(x);
      torch::Tensor loss;
      if (rk.size == 1) {
        loss = torch::nn::functional::cross_entropy(roomLogits, roomT) +
               torch::nn::functional::binary_cross_entropy_with_logits(catLogits, objT);
      } else {
        namespace F = torch::nn::functional;
        loss = F::cross_entropy(roomLogits, roomT, F::CrossEntropyFuncOptions().reduction(torch::kSum)) / double(o.batch) +
               F::binary_cross_entropy_with_logits(catLogits, objT,
                                                   F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kSum)) /
                   double(o.batch * kCategories);
      }
      opt.zero_grad();
      loss.backward();
      reduceGradients(opt, 1.0);
      opt.step();
      double lossValue = loss.item<double>();
      allReduceSum(&lossValue, 1);
      lossSum += lossValue;
      bar.update(step + 1);
    }
    epochLosses.push_back(lossSum / double(stepsPerEpoch));
    if (writer)
      writeCheckpoint(ckpt, "net", *net, opt,
                      {{"settings", settings}, {"epoch", e + 1}, {"loss_sum", lossSum}, {"epoch_losses", epochLosses}, {"rng", rngState(rng)},
                       {"train_seconds", secondsBefore + clock.seconds()}});
    if (o.stopAfterEpochs > 0 && e + 1 == o.stopAfterEpochs && e + 1 < o.epochs) {
      bar.finish();
      return r;  // as if killed here: the checkpoint stays, nothing is exported
    }
  }
  bar.finish();
  r.trainSeconds = secondsBefore + clock.seconds();
  broadcastModule(*net);  // the running statistics and weights of rank 0 on every rank, exactly

  const Scores unseen = evaluate(net, test);
  r.roomAccuracy = unseen.roomAccuracy;
  r.objectMicroF1 = unseen.microF1;
  r.objectLabelAccuracy = unseen.labelAccuracy;
  r.trainRoomAccuracy = evaluate(net, train, 2048).roomAccuracy;
  if (!writer) return r;

  // Export: the feature net, batch norm folded.
  net->eval();
  const agent::NetSpec spec = net->toSpec();
  r.dim = spec.featureDim();
  r.multiplyAdds = spec.multiplyAdds();
  r.parameters = spec.parameters();
  r.onnx = o.out;
  r.json = o.out.substr(0, o.out.size() - 5) + ".json";
  std::ostringstream doc;
  doc << "justask default CNN: 36-view features, D = " << r.dim << "; trained with `" << o.command << "`";
  agent::writeOnnx(spec, r.onnx, doc.str());
  r.seconds = total.seconds();

  nlohmann::json j;
  j["model"] = fs::path(r.onnx).filename().string();
  j["output"] = "features";
  j["feature_dim"] = r.dim;
  j["input"] = {3, o.size, o.size};
  j["preprocess"] = {{"resize", o.size},
                     {"crop", o.size},
                     {"bgr", false},
                     {"scale", 1.0 / 255.0},
                     {"mean", {kMean[0], kMean[1], kMean[2]}},
                     {"std", {kStd[0], kStd[1], kStd[2]}}};
  j["views"] = {{"width", o.size},
                {"height", o.size},
                {"vfov_deg", o.vfovDeg},
                {"note", "trained on square renders; 640x480 views (vfov 60) resized and centre-cropped by the "
                         "preprocessing above show the same field"}};
  j["multiply_adds"] = r.multiplyAdds;
  j["parameters"] = r.parameters;
  j["architecture"] = "4x4 stride-4 conv 3->16, 3x3 stride-2 convs 16->32->64->128->256, batch norm folded, ReLU, "
                      "global average pool";
  std::vector<std::string> cats;
  for (int c = 1; c <= kCategories; ++c) cats.push_back(scene::mpcat40()[size_t(c)].name);
  j["training"] = {{"command", o.command},
                   {"dataset", o.dataset},
                   {"seed", o.seed},
                   {"train_scans", r.trainScans},
                   {"train_images", r.trainImages},
                   {"views_per_viewpoint", o.viewsPerViewpoint},
                   {"epochs", o.epochs},
                   {"batch", o.batch},
                   {"lr", o.lr},
                   {"train_crop", o.trainCrop},
                   {"render_seconds", r.renderSeconds},
                   {"train_seconds", r.trainSeconds},
                   {"final_epoch_mean_loss", stepsPerEpoch ? lossSum / double(stepsPerEpoch) : 0.0},
                   {"epoch_mean_losses", epochLosses},
                   {"targets", "room type in view (classes = Matterport region codes) and visible mpcat40 "
                               "categories 1..40 (>= " + std::to_string(o.visibleFraction * 100) + "% of pixels)"},
                   {"room_classes", kRoomCodes},
                   {"categories", cats}};
  j["accuracy_unseen"] = {{"scans", testScans},
                          {"images", r.testImages},
                          {"room_top1", r.roomAccuracy},
                          {"room_majority_baseline", r.roomMajorityBaseline},
                          {"objects_micro_f1", r.objectMicroF1},
                          {"objects_label_accuracy", r.objectLabelAccuracy},
                          {"train_room_top1", r.trainRoomAccuracy}};
  writeFileAtomic(r.json, j.dump(2) + "\n");
  return r;
}

std::string formatCnnTrainResult(const CnnTrainResult& r) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << "default CNN: D = " << r.dim << ", " << double(r.multiplyAdds) / 1e6 << " M multiply-adds, " << r.parameters
    << " parameters\n";
  o << "  trained on " << r.trainImages << " views of " << r.trainScans << " training houses (render "
    << r.renderSeconds << " s, train " << r.trainSeconds << " s)\n";
  o << "  unseen houses (" << r.testScans << ", " << r.testImages << " views): room type top-1 " << r.roomAccuracy
    << " (majority baseline " << r.roomMajorityBaseline << ", training views " << r.trainRoomAccuracy
    << "), objects micro-F1 " << r.objectMicroF1 << ", label accuracy " << r.objectLabelAccuracy << "\n";
  o << "  -> " << r.onnx << " and " << r.json << " in " << r.seconds << " s\n";
  return o.str();
}

}  // namespace justask::train
