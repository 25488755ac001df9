#include "justask/features/precompute.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "justask/core/append_log.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/ranks.h"
#include "justask/core/json_util.h"
#include "justask/core/progress.h"
#include "justask/core/string_util.h"
#include "justask/core/timer.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/renderer/panorama.h"
#include "justask/scene/mesh_io.h"

#include "dataset_scans.h"

namespace justask::features {

namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------
// Work log: "JAFWLOG1" | u32 length | fingerprint text | u64 FNV-1a(fingerprint), then
// records: u32 kRecordMagic | u32 payload length | payload | u64 FNV-1a(payload).
// Payload: u16 + scan, u16 + viewpoint, i32 image_w, i32 image_h, f64 vfov, i32 D, 36 x D f32.
// All little-endian (the machines we run on).
constexpr char kLogMagic[8] = {'J', 'A', 'F', 'W', 'L', 'O', 'G', '1'};
constexpr uint32_t kRecordMagic = 0x5256414au;  // "JAVR"

uint64_t fnv1a(const char* data, size_t n, uint64_t h = 1469598103934665603ull) {
  for (size_t i = 0; i < n; ++i) {
    h ^= uint8_t(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
bool get(const std::string& s, size_t& pos, size_t end, T& v) {
  if (pos + sizeof(T) > end) return false;
  std::memcpy(&v, s.data() + pos, sizeof(T));
  pos += sizeof(T);
  return true;
}

std::string encodeRecord(const ViewpointFeatures& vf, int dim) {
  std::string p;
  put(p, uint16_t(vf.scan.size()));
  p += vf.scan;
  put(p, uint16_t(vf.viewpoint.size()));
  p += vf.viewpoint;
  put(p, int32_t(vf.imageW));
  put(p, int32_t(vf.imageH));
  put(p, vf.vfov);
  put(p, int32_t(dim));
  p.append(reinterpret_cast<const char*>(vf.values()), vf.size() * sizeof(float));
  std::string r;
  put(r, kRecordMagic);
  put(r, uint32_t(p.size()));
  r += p;
  put(r, fnv1a(p.data(), p.size()));
  return r;
}

bool decodePayload(const std::string& s, size_t pos, size_t end, ViewpointFeatures& vf) {
  uint16_t n = 0;
  if (!get(s, pos, end, n) || pos + n > end) return false;
  vf.scan.assign(s, pos, n);
  pos += n;
  if (!get(s, pos, end, n) || pos + n > end) return false;
  vf.viewpoint.assign(s, pos, n);
  pos += n;
  int32_t w = 0, h = 0, d = 0;
  if (!get(s, pos, end, w) || !get(s, pos, end, h) || !get(s, pos, end, vf.vfov) || !get(s, pos, end, d)) return false;
  if (d <= 0 || end - pos != size_t(d) * kViewsPerViewpoint * sizeof(float)) return false;
  vf.imageW = w;
  vf.imageH = h;
  vf.data.resize(size_t(d) * kViewsPerViewpoint);
  std::memcpy(vf.data.data(), s.data() + pos, end - pos);
  return true;
}

struct LogContents {
  bool exists = false;
  std::string fingerprint;
  std::vector<ViewpointFeatures> records;
  size_t goodBytes = 0;   ///< length of the valid prefix
  size_t totalBytes = 0;
};

/// Reads the valid prefix of a work log: a torn or corrupt tail ends it.
LogContents readLog(const std::string& path) {
  LogContents c;
  std::error_code ec;
  if (!fs::exists(path, ec)) return c;
  c.exists = true;
  const std::string s = readFile(path);
  c.totalBytes = s.size();
  size_t pos = 0;
  uint32_t len = 0;
  uint64_t sum = 0;
  if (s.size() < sizeof(kLogMagic) || std::memcmp(s.data(), kLogMagic, sizeof(kLogMagic)) != 0) {
    if (s.size() >= sizeof(kLogMagic)) throw FormatError(path, "header", "not a justask feature work log");
    return c;  // a header torn by a kill: start over
  }
  pos = sizeof(kLogMagic);
  if (!get(s, pos, s.size(), len) || pos + len + 8 > s.size()) return c;
  c.fingerprint.assign(s, pos, len);
  pos += len;
  get(s, pos, s.size(), sum);
  if (sum != fnv1a(c.fingerprint.data(), c.fingerprint.size())) {
    c.fingerprint.clear();
    return c;
  }
  c.goodBytes = pos;
  while (true) {
    uint32_t magic = 0;
    size_t p = pos;
    if (!get(s, p, s.size(), magic) || magic != kRecordMagic) break;
    if (!get(s, p, s.size(), len) || p + len + 8 > s.size()) break;
    const size_t start = p, end = p + len;
    p = end;
    get(s, p, s.size(), sum);
    if (sum != fnv1a(s.data() + start, len)) break;
    ViewpointFeatures vf;
    if (!decodePayload(s, start, end, vf)) break;
    c.records.push_back(std::move(vf));
    pos = p;
    c.goodBytes = pos;
  }
  return c;
}

std::string fileDigest(const std::string& path) {
  const std::string bytes = readFile(path);
  std::ostringstream o;
  o << bytes.size() << ":" << std::hex << fnv1a(bytes.data(), bytes.size());
  return o.str();
}


// ---------------------------------------------------------------------------------------
// A bounded queue between the renderer thread and the CNN.
struct RenderedViewpoint {
  std::string scan, viewpoint;
  std::vector<renderer::ImageRGB> views;
};

class BoundedQueue {
 public:
  explicit BoundedQueue(size_t cap) : cap_(std::max<size_t>(1, cap)) {}
  /// False when the queue was closed by the consumer.
  bool push(RenderedViewpoint item) {
    std::unique_lock<std::mutex> l(m_);
    notFull_.wait(l, [&] { return items_.size() < cap_ || cancelled_; });
    if (cancelled_) return false;
    items_.push_back(std::move(item));
    notEmpty_.notify_one();
    return true;
  }
  /// False at the end (producer finished and the queue is empty).
  bool pop(RenderedViewpoint& item) {
    std::unique_lock<std::mutex> l(m_);
    notEmpty_.wait(l, [&] { return !items_.empty() || done_; });
    if (items_.empty()) return false;
    item = std::move(items_.front());
    items_.pop_front();
    notFull_.notify_one();
    return true;
  }
  void finish() {
    std::lock_guard<std::mutex> l(m_);
    done_ = true;
    notEmpty_.notify_all();
  }
  void cancel() {
    std::lock_guard<std::mutex> l(m_);
    cancelled_ = true;
    notFull_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable notFull_, notEmpty_;
  std::deque<RenderedViewpoint> items_;
  size_t cap_;
  bool done_ = false, cancelled_ = false;
};

std::array<float, 3> jsonTriple(const nlohmann::json& j, const std::string& path, const char* key) {
  if (!j.is_array() || j.size() != 3) throw FormatError(path, std::string("preprocess.") + key, "expected 3 numbers");
  std::array<float, 3> v{};
  for (size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw FormatError(path, std::string("preprocess.") + key, "expected 3 numbers");
    v[i] = j[i].get<float>();
  }
  return v;
}

}  // namespace

std::string defaultCnnPath() {
  const std::string rel = "models/default_cnn.onnx";
  std::vector<std::string> tried;
  if (const char* env = std::getenv("JUSTASK_ASSETS")) tried.push_back(joinPath(env, rel));
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tried.push_back((exe.parent_path() / "../assets" / rel).lexically_normal().string());
    tried.push_back((exe.parent_path() / "../../assets" / rel).lexically_normal().string());
  }
#ifdef JUSTASK_FEATURES_SOURCE_DIR
  tried.push_back(std::string(JUSTASK_FEATURES_SOURCE_DIR) + "/assets/" + rel);
#endif
  for (const auto& p : tried) {
    if (fs::is_regular_file(p, ec)) return p;
  }
  throw IoError("the default CNN (assets/" + rel + ") was not found; tried " + joinList(tried) +
                " (set JUSTASK_ASSETS to the assets folder, or pass --model)");
}

ExtractorOptions modelExtractorOptions(const std::string& model) {
  ExtractorOptions o;
  o.model = model;
  const std::string sidecar = (fs::path(model).parent_path() / fs::path(model).stem()).string() + ".json";
  std::error_code ec;
  if (!fs::is_regular_file(sidecar, ec)) return o;
  const nlohmann::json j = parseJson(readFile(sidecar), sidecar);
  if (j.contains("output")) {
    if (!j["output"].is_string()) throw FormatError(sidecar, "output", "expected a string");
    o.outputLayer = j["output"].get<std::string>();
  }
  if (j.contains("preprocess")) {
    const nlohmann::json& p = j["preprocess"];
    if (!p.is_object()) throw FormatError(sidecar, "preprocess", "expected an object");
    auto integer = [&](const char* key, int& v) {
      v = intKeyIn(p, key, v, 0, 1 << 16, sidecar, std::string("preprocess.") + key);
    };
    integer("resize", o.pre.resize);
    integer("crop", o.pre.crop);
    if (p.contains("bgr")) {
      if (!p["bgr"].is_boolean()) throw FormatError(sidecar, "preprocess.bgr", "expected true or false");
      o.pre.bgr = p["bgr"].get<bool>();
    }
    if (p.contains("mean")) o.pre.mean = jsonTriple(p["mean"], sidecar, "mean");
    if (p.contains("std")) o.pre.std = jsonTriple(p["std"], sidecar, "std");
    if (p.contains("scale")) {
      if (!p["scale"].is_number()) throw FormatError(sidecar, "preprocess.scale", "expected a number");
      o.pre.scale = p["scale"].get<float>();
    }
  }
  return o;
}

std::vector<std::string> datasetSplitScans(const std::string& dataset, const std::string& split) {
  const std::string path = joinPath(dataset, "tasks/R2R_" + split + ".json");
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw IoError(path + ": task file of split '" + split + "' not found");
  const nlohmann::json j = parseJson(readFile(path), path);
  if (!j.is_array()) throw FormatError(path, "top level", "expected an array of tasks");
  std::vector<std::string> scans;
  std::set<std::string> seen;
  for (size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_object() || !j[i].contains("scan") || !j[i]["scan"].is_string())
      throw FormatError(path, "task " + std::to_string(i), "missing string field 'scan'");
    const std::string s = j[i]["scan"].get<std::string>();
    if (seen.insert(s).second) scans.push_back(s);
  }
  return scans;
}

std::vector<std::string> datasetSplitScans(const std::string& dataset, const std::vector<std::string>& splits) {
  std::vector<std::string> scans;
  for (const auto& split : splits) {
    for (const auto& scan : datasetSplitScans(dataset, split)) {
      if (std::find(scans.begin(), scans.end(), scan) == scans.end()) scans.push_back(scan);
    }
  }
  return scans;
}

std::string workLogPath(const std::string& out) { return out + ".worklog"; }

std::string rankWorkLogPath(const std::string& out, int rank) {
  return rank == 0 ? workLogPath(out) : workLogPath(out) + "." + std::to_string(rank);
}

std::vector<std::string> existingWorkLogs(const std::string& out) {
  std::vector<std::string> found;
  std::error_code ec;
  const std::string log = workLogPath(out);
  if (fs::exists(log, ec)) found.push_back(log);
  const fs::path p(log);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".";
  std::vector<std::pair<long, std::string>> ranked;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 6) continue;
    ranked.emplace_back(std::stol(digits), (dir / name).string());
  }
  std::sort(ranked.begin(), ranked.end());
  for (auto& r : ranked) found.push_back(std::move(r.second));
  return found;
}
std::string fingerprintPath(const std::string& out) { return out + ".fingerprint"; }

PrecomputeResult precomputeFeatures(const PrecomputeOptions& opt) {
  Stopwatch clock;
  PrecomputeResult res;
  // 1. Validate everything before any work.
  if (opt.out.empty()) throw InvalidArgument("features: --out is required");
  const std::string ext = lowerExtension(opt.out);
  if (ext != ".tsv" && ext != ".h5" && ext != ".hdf5")
    throw InvalidArgument("features: --out must end in .tsv, .h5 or .hdf5, got '" + opt.out + "'");
  if (opt.width <= 0 || opt.height <= 0)
    throw InvalidArgument("features: view size must be positive, got " + std::to_string(opt.width) + " x " +
                          std::to_string(opt.height));
  if (!(opt.vfovDeg > 0 && opt.vfovDeg < 180))
    throw InvalidArgument("features: --vfov must be in (0, 180) degrees, got " + std::to_string(opt.vfovDeg));
  if (opt.batch <= 0) throw InvalidArgument("features: --batch must be positive, got " + std::to_string(opt.batch));
  std::error_code ec;
  if (opt.dataset.empty() || !fs::is_directory(opt.dataset, ec))
    throw IoError("features: dataset folder '" + opt.dataset + "' not found");
  const std::vector<std::string> scans = datasetScanNames(opt.dataset, opt.scans, "features");
  res.model = opt.model.empty() ? defaultCnnPath() : opt.model;
  if (!fs::is_regular_file(res.model, ec)) throw IoError("features: model file '" + res.model + "' not found");
  const std::vector<DatasetScan> scanList = loadDatasetScans(opt.dataset, scans, "features");
  for (const auto& sc : scanList) res.viewpoints += size_t(sc.graph->size());

  const std::string logPath = workLogPath(opt.out);

  // 2. The extractor (loads the model; its dimension goes into the fingerprint).
  ExtractorOptions eo = modelExtractorOptions(res.model);
  eo.weights = opt.weights;
  if (opt.pre) eo.pre = *opt.pre;
  if (!opt.outputLayer.empty()) eo.outputLayer = opt.outputLayer;
  eo.batch = opt.batch;
  eo.threads = opt.threads;
  FeatureExtractor extractor(eo);
  res.dim = extractor.dim();

  std::ostringstream fp;
  fp.precision(17);
  fp << "model " << fileDigest(res.model) << "\nweights " << (opt.weights.empty() ? "-" : fileDigest(opt.weights))
     << "\noutput " << eo.outputLayer << "\ndim " << res.dim << "\nview " << opt.width << "x" << opt.height << " vfov "
     << opt.vfovDeg << "\npre " << eo.pre.resize << " " << eo.pre.crop << " " << eo.pre.bgr << " " << eo.pre.scale;
  for (int c = 0; c < 3; ++c) fp << " " << eo.pre.mean[size_t(c)] << "/" << eo.pre.std[size_t(c)];
  fp << "\nscans";
  for (const auto& s : scans) fp << " " << s;
  fp << "\n";
  const std::string fingerprint = fp.str();

  // Under mpirun the ranks share the work: the same settings on every rank, checked first.
  const RankInfo& rk = ranks();
  requireSameSettings("features", fingerprint + "out " + opt.out + "\nviewpoints " + std::to_string(res.viewpoints) +
                                      "\nstore " + ext + (opt.precision == Precision::Float16 ? " float16" : "") + "\n");
  const bool leader = rk.rank == 0;
  const std::string ownLog = rankWorkLogPath(opt.out, rk.rank);

  // A finished store (no work log) is reused only when its fingerprint file says it was made
  // with this model and these settings: a store of another CNN has the same shape and would
  // pass silently.
  const std::string printPath = fingerprintPath(opt.out);
  // A run killed while writing the store or its fingerprint left their temporaries (only
  // rank 0 writes them; a pid is only meaningful on its own machine).
  if (leader) {
    removeStaleTemporariesOf(opt.out);
    removeStaleTemporariesOf(printPath);
  }
  const std::vector<std::string> logs = existingWorkLogs(opt.out);
  if (fs::exists(opt.out, ec) && logs.empty()) {
    const bool hasPrint = fs::exists(printPath, ec);
    if (hasPrint && readFile(printPath) == fingerprint) {
      res.alreadyDone = true;
      res.complete = true;
      res.seconds = clock.seconds();
      return res;
    }
    if (!opt.replaceStale) {
      throw InvalidArgument("features: the store " + opt.out + " exists but " +
                            (hasPrint ? "was made with another model or other settings (" + printPath + ")"
                                      : "has no " + printPath + " saying how it was made") +
                            "; remove it or choose another --out");
    }
  }

  // 3. Resume from the work logs: every rank's (of this run's or an earlier run's rank count)
  // is read by every rank, so they agree on what is left.
  std::set<std::string> wanted;
  for (const auto& sc : scanList)
    for (int i = 0; i < sc.graph->size(); ++i) wanted.insert(FeatureStore::key(sc.id, sc.graph->viewpoint(i).id));
  std::set<std::string> done;
  bool ownLogFresh = true;
  size_t ownGoodBytes = 0;
  std::vector<std::string> staleLogs;
  for (const std::string& path : logs) {
    LogContents log = readLog(path);
    const bool own = path == ownLog;
    if (!log.fingerprint.empty() && log.fingerprint != fingerprint) {
      if (!opt.replaceStale)
        throw InvalidArgument("features: the work log " + path +
                              " was written with another model or other settings; remove it to start over");
      staleLogs.push_back(path);
      continue;
    }
    for (const auto& r : log.records) {
      const std::string k = FeatureStore::key(r.scan, r.viewpoint);
      if (wanted.count(k)) done.insert(k);
    }
    if (own) {
      ownLogFresh = log.fingerprint.empty();
      ownGoodBytes = log.goodBytes;
      res.droppedBytes = ownLogFresh ? log.totalBytes : log.totalBytes - log.goodBytes;
    }
  }
  res.resumed = done.size();
  barrier();  // every rank has read every log: from here on each writes its own
  if (leader)
    for (const std::string& path : staleLogs) fs::remove(path, ec);
  if (std::find(staleLogs.begin(), staleLogs.end(), ownLog) != staleLogs.end()) ownLogFresh = true;
  std::string header;
  if (ownLogFresh) {
    header.assign(kLogMagic, sizeof(kLogMagic));
    put(header, uint32_t(fingerprint.size()));
    header += fingerprint;
    put(header, fnv1a(fingerprint.data(), fingerprint.size()));
  }
  {
    const fs::path parent = fs::path(opt.out).parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (ec) throw IoError("features: cannot create the folder " + parent.string() + ": " + ec.message());
  }

  // This rank's share: an equal slice of the viewpoints left, in scan order (so a rank loads
  // few meshes and the ranks' work is balanced by the scans' sizes).
  std::vector<std::pair<size_t, int>> left;  // scan index, viewpoint index
  for (size_t sIdx = 0; sIdx < scanList.size(); ++sIdx)
    for (int i = 0; i < scanList[sIdx].graph->size(); ++i)
      if (!done.count(FeatureStore::key(scanList[sIdx].id, scanList[sIdx].graph->viewpoint(i).id)))
        left.emplace_back(sIdx, i);
  const auto [from, to] = rankSlice(left.size());
  std::vector<std::pair<size_t, std::vector<int>>> todo;  // scan index, viewpoint indices
  for (size_t k = from; k < to; ++k) {
    if (todo.empty() || todo.back().first != left[k].first) todo.emplace_back(left[k].first, std::vector<int>{});
    todo.back().second.push_back(left[k].second);
  }
  const size_t remaining = to - from;

  // 4. Render (thread) -> bounded queue -> CNN (this thread) -> this rank's work log.
  renderer::RenderSettings rs;
  rs.width = opt.width;
  rs.height = opt.height;
  rs.vfov = opt.vfovDeg * kPi / 180.0;
  rs.validate();
  ProgressBar bar("features " + std::to_string(res.viewpoints) + " viewpoints" +
                      (rk.size > 1 ? " (" + std::to_string(rk.size) + " ranks)" : ""),
                  res.viewpoints, opt.progress && leader);
  bar.resumeAt(done.size());
  RankProgress progress;
  std::exception_ptr failure;
  bool stoppedEarly = false;
  try {
    // The valid prefix is kept (a torn record cut off, with a message) and appended to.
    if (!ownLogFresh) truncateAppendedLog(ownLog, ownGoodBytes, "a torn record");
    AppendLog writer(ownLog, ownLogFresh);
    if (ownLogFresh) writer.append(header);
    if (remaining > 0) {
      renderer::BackendRequest req;
      req.backend = opt.backend;
      req.threads = opt.renderThreads;
      std::unique_ptr<renderer::Renderer> rend = renderer::createRenderer(req);
      res.rendererDescription = rend->description();
      BoundedQueue queue(size_t(std::max(1, opt.queueDepth)));
      std::exception_ptr renderError;
      std::atomic<double> renderSeconds{0};
      std::thread producer([&] {
        try {
          double busy = 0;
          for (const auto& [sIdx, vps] : todo) {
            const DatasetScan& sc = scanList[sIdx];
            Stopwatch t;
            rend->setScene(scene::loadScene(sc.mesh));
            for (int i : vps) {
              const navgraph::Viewpoint& vp = sc.graph->viewpoint(i);
              RenderedViewpoint item;
              item.scan = sc.id;
              item.viewpoint = vp.id;
              std::vector<renderer::Frame> frames = renderer::renderDiscretizedViews(*rend, vp.position, rs);
              item.views.reserve(frames.size());
              for (auto& f : frames) item.views.push_back(std::move(f.rgb));
              busy += t.seconds();
              if (!queue.push(std::move(item))) {
                renderSeconds = busy;
                queue.finish();
                return;
              }
              t.reset();
            }
          }
          renderSeconds = busy;
        } catch (...) {
          renderError = std::current_exception();
        }
        queue.finish();
      });
      try {
        RenderedViewpoint item;
        while (queue.pop(item)) {
          Stopwatch t;
          ViewpointFeatures vf;
          vf.scan = item.scan;
          vf.viewpoint = item.viewpoint;
          vf.imageW = opt.width;
          vf.imageH = opt.height;
          vf.vfov = opt.vfovDeg;
          vf.data = extractor.extract(item.views);
          res.cnnSeconds += t.seconds();
          writer.append(encodeRecord(vf, res.dim));
          ++res.computed;
          progress.add(1);
          if (leader) bar.update(done.size() + size_t(progress.total()));
          if (opt.stopAfter > 0 && res.computed >= opt.stopAfter) break;
        }
      } catch (...) {
        queue.cancel();
        producer.join();
        throw;
      }
      queue.cancel();
      producer.join();
      res.renderSeconds = renderSeconds;
      if (renderError) std::rethrow_exception(renderError);
      stoppedEarly = opt.stopAfter > 0 && res.computed >= opt.stopAfter && res.computed < remaining;
    }
  } catch (...) {
    failure = std::current_exception();
  }
  agreeOnOutcome("features", failure);  // every rank's work is in its log, or the job stops here
  progress.finish();
  res.ranks = rk.size;
  res.computedByAll = size_t(progress.total());
  // As if killed (a test's stopAfter on any rank): the work logs stay.
  const std::vector<std::string> stops = allGather(stoppedEarly ? "1" : "");
  if (std::any_of(stops.begin(), stops.end(), [](const std::string& x) { return !x.empty(); })) {
    res.seconds = clock.seconds();
    return res;
  }

  // 5. Compact (rank 0): the store from every work log (atomic), then drop the logs.
  std::exception_ptr mergeFailure;
  if (leader) {
    try {
      bar.update(res.viewpoints);
      bar.finish();
      FeatureStore store;
      const std::vector<std::string> allLogs = existingWorkLogs(opt.out);  // every rank's, this run's too
      for (const std::string& path : allLogs) {
        LogContents log = readLog(path);
        if (log.fingerprint != fingerprint) continue;
        for (auto& r : log.records) {
          const std::string k = FeatureStore::key(r.scan, r.viewpoint);
          if (wanted.count(k) && !store.contains(r.scan, r.viewpoint)) store.put(std::move(r));
        }
      }
      if (store.size() != wanted.size())
        throw IoError("features: the work logs of " + opt.out + " hold " + std::to_string(store.size()) + " of " +
                      std::to_string(wanted.size()) + " viewpoints after every rank finished");
      saveFeatureStore(store, opt.out, opt.precision);
      writeFileAtomic(printPath, fingerprint);
      for (const std::string& path : allLogs) fs::remove(path, ec);
    } catch (...) {
      mergeFailure = std::current_exception();
    }
  }
  agreeOnOutcome("features", mergeFailure);
  res.complete = true;
  res.seconds = clock.seconds();
  return res;
}

}  // namespace justask::features
