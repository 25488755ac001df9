#pragma once
// What the web app's tests serve: a tiny procedural dataset with its meshes (one training house,
// two unseen ones), its vocabulary and two untrained blind agents (ASA and base) with small
// sizes, built once per build of the test binary next to it (the test processes of one ctest
// run share it under a file lock); and a few HTTP helpers, raw requests included.

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "justask/agent/model.h"
#include "justask/agent/model_io.h"
#include "justask/serve/server.h"
#include "justask/tasks/dataset.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/tokenizer.h"

namespace justask::testing {

struct ServeData {
  std::string dataset, vocab, asa, base;
};

inline const ServeData& serveData() {
  static const ServeData d = [] {
    namespace fs = std::filesystem;
    const fs::path exe = fs::read_symlink("/proc/self/exe");
    const std::string dir = (exe.parent_path() / "serve_data").string();
    fs::create_directories(dir);
    const std::string stamp = std::to_string(fs::last_write_time(exe).time_since_epoch().count());
    struct Lock {
      int fd;
      ~Lock() { ::close(fd); }
    } lock{::open((dir + "/.lock").c_str(), O_CREAT | O_RDWR, 0644)};
    if (lock.fd < 0 || ::flock(lock.fd, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + dir + "/.lock");
    ServeData out{dir + "/dataset", dir + "/agents/vocab.txt", dir + "/agents/asa.pt", dir + "/agents/base.pt"};
    std::string built;
    std::getline(std::ifstream(dir + "/built_for"), built);
    if (built != stamp) {
      fs::remove_all(out.dataset);
      fs::remove_all(dir + "/agents");
      tasks::DatasetOptions o;
      o.out = out.dataset;
      o.trainHouses = 1;
      o.unseenHouses = 2;
      o.pathsPerHouse = 6;
      o.threads = 1;
      o.progress = false;
      tasks::generateDataset(o);
      const auto train = tasks::TaskSet::load(out.dataset + "/tasks/R2R_train.json");
      fs::create_directories(dir + "/agents");
      tasks::buildVocab(train.allInstructions(), 1).save(out.vocab);
      const tasks::Vocab vocab = tasks::Vocab::load(out.vocab);
      for (const char* policy : {"asa", "base"}) {
        agent::ModelConfig c;
        c.vocabSize = vocab.size();
        c.featureSize = 0;
        c.wordEmbedding = 16;
        c.hidden = 32;
        c.actionEmbedding = 16;
        c.dropout = 0;
        c.featureDropout = 0;
        torch::manual_seed(7);
        agent::EnvDropModel model(c);
        agent::saveAgent(std::string(policy) == "asa" ? out.asa : out.base, model, {{"policy", policy}});
      }
      std::ofstream(dir + "/built_for") << stamp << "\n";
    }
    return out;
  }();
  return d;
}

/// Server options on the test data: a free port, a fresh state folder, tiny renders.
inline serve::ServeOptions serveOptions(const std::string& state) {
  const ServeData& d = serveData();
  serve::ServeOptions o;
  o.dataset = d.dataset;
  o.agent = d.asa;
  o.baseAgent = d.base;
  o.vocab = d.vocab;
  o.state = state;
  o.port = 0;
  o.token = "0123456789abcdef0123456789abcdef";
  o.viewWidth = 160;
  o.viewHeight = 120;
  o.panoramaWidth = 256;
  o.web = std::string(JUSTASK_SOURCE_DIR) + "/serve/web";
  return o;
}

/// The status line's code of a raw HTTP request sent as is, and the whole reply.
inline int rawRequest(int port, const std::string& request, std::string* reply = nullptr) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may close early (413) while we still send
    sent += size_t(n);
  }

  std::string all;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof(buf), 0)) > 0;) all.append(buf, size_t(n));
  ::close(fd);
  if (reply) *reply = all;
  if (all.compare(0, 9, "HTTP/1.1 ") != 0 || all.size() < 12) return -1;
  return std::stoi(all.substr(9, 3));
}

}  // namespace justask::testing
