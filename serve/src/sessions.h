#pragma once
// The sessions of the web app (no HTTP here, no torch in this header): each is one episode
// played by an agent under a policy, with a person answering its questions, or by a person as
// the agent. A session's worker thread runs the rollout; a question waits for the person's
// answer. Every answer is appended (fsync'd) to the session's journal before the agent acts on
// it; a restarted server replays the journal and stops at the first unanswered question.

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

#include "justask/serve/api_requests.h"
#include "justask/serve/server.h"

namespace justask::serve {

class SessionManager {
 public:
  /// Loads the world, the tasks and checks the agent files; reads the sessions in
  /// <state>/sessions/ (they start again on first use).
  explicit SessionManager(const ServeOptions& options);
  ~SessionManager();

  Reply episodes() const;                      ///< GET /api/episodes
  Reply sessions();                            ///< GET /api/sessions
  Reply create(const std::string& body);       ///< POST /api/sessions
  Reply state(const std::string& id);          ///< GET /api/sessions/ID
  Reply answer(const std::string& id, const std::string& body);  ///< POST /api/sessions/ID/answer
  /// The JPEG of question `number` while it is the one asked; false when there is none.
  bool snapshot(const std::string& id, int number, std::string& jpeg);
  /// The look-around equirect JPEG at the session's current viewpoint; false for no session.
  bool panorama(const std::string& id, std::string& jpeg);
  /// Ends every session's thread (a waiting question stays unanswered in the journal).
  void shutdown();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace justask::serve
