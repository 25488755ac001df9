#pragma once
// `justask serve`: the web app where a person answers the agent's questions (docs/SERVE.md).
// An HTTP server on 127.0.0.1 (cpp-httplib) with a random access token, the page's static
// files (serve/web/), and a JSON API: episodes, sessions (an agent under a policy on one
// episode, or a person acting as the agent), the asking snapshot of each question, answers.
// Sessions are journalled (one fsync'd line per answer) and resume after a restart; each
// finished episode is appended to the interaction log (tasks/exploration.h) that
// `justask tasks augment --log` reads.

#include <cstddef>
#include <memory>
#include <string>

namespace justask::serve {

/// What the server runs on and how it is reached.
struct ServeOptions {
  std::string dataset;    ///< dataset folder: scans/<scan>/<scan>.glb, connectivity/, tasks/
  std::string agent;      ///< the ASA agent file (policy asa; MC and base too unless baseAgent)
  std::string baseAgent;  ///< the agent MC and the base policy run ("" = `agent`)
  std::string vocab;      ///< train_vocab.txt ("" = the one *vocab.txt file beside the agent)
  std::string features;   ///< feature store ("" = blind unless pixels)
  bool pixels = false;    ///< end to end: the CNN on the rendered views (the dataset's meshes)
  std::string tasks;      ///< task file ("" = <dataset>/tasks/R2R_val_unseen.json)
  std::string state = "serve_state";  ///< sessions/ and interactions.jsonl
  std::string web;        ///< the page's folder ("" = findWebRoot())
  std::string host = "127.0.0.1";
  int port = 8080;        ///< 0 = any free port
  std::string token;      ///< access token ("" = 32 random hex digits)
  std::size_t bodyLimit = 16 * 1024;  ///< request bodies above this many bytes: 413
  int viewWidth = 640, viewHeight = 480;  ///< the asking snapshot's view, pixels
  int panoramaWidth = 1024;               ///< the look-around equirect (height = width / 2)
  double epsilon = 0.5;   ///< MC's default threshold (a session may give its own)
  int maxQuestions = 10;
  int maxActions = 35;
  int threads = 8;        ///< HTTP worker threads
  /// Sessions not yet finished at most (each holds a rollout thread waiting for its person);
  /// creating one more is refused with 429 until one finishes.
  int maxOpenSessions = 64;
};

/// The folder of the page's files: $JUSTASK_WEB, next to the executable (../serve/web,
/// ../../serve/web) or the source tree's serve/web. Throws IoError listing what it tried.
std::string findWebRoot();

/// The server: loads the world, tasks and agents, then serves on start() until stop().
class Server {
 public:
  /// Loads everything; throws (naming the file) on bad input. Nothing is bound yet.
  explicit Server(ServeOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds options.host:options.port and serves on a thread of its own; returns the port.
  /// Throws IoError when the address cannot be bound.
  int start();
  /// Stops serving (waits for the handlers) and closes the sessions' threads.
  void stop();
  /// Blocks until stop() (from another thread or a signal handler).
  void wait();
  /// http://host:port/?token=TOKEN
  std::string url() const;
  const std::string& token() const;
  const ServeOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// `justask serve`: starts, prints the URL (and a warning when the host is not 127.0.0.1),
/// serves until SIGINT / SIGTERM.
void runServe(const ServeOptions& options);

}  // namespace justask::serve
