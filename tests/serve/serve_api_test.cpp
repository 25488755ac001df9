// The web app's HTTP API and its security rules (docs/SERVE.md): the token (401), static files
// from the app's folder only (404 for traversal, encoded, absolute, symlinks, directories), the
// body limit before routing (413), JSON errors naming the field, the CSP; sessions that follow
// the answers, the journal and the interaction log, resuming after a restart, several at once.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/serve/server.h"
#include "justask/serve/static_files.h"
#include "justask/tasks/exploration.h"
#include "serve/serve_fixture.h"
// After Eigen: <resolv.h> (through httplib) defines a macro `_res` that Eigen uses as a name.
#include <httplib.h>
#include "test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace justask;
using justask::testing::rawRequest;
using justask::testing::serveOptions;

namespace {

std::string freshState(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/justask_serve_" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  return dir;
}

// A client that sends the token as the cookie.
struct Api {
  httplib::Client cli;
  explicit Api(int port, const std::string& token) : cli("127.0.0.1", port) {
    cli.set_read_timeout(60, 0);
    cli.set_default_headers({{"Cookie", "justask_token=" + token}});
  }
  json get(const std::string& path, int want = 200) {
    auto r = cli.Get(path.c_str());
    EXPECT_TRUE(r) << path;
    if (!r) return json();
    EXPECT_EQ(r->status, want) << path << ": " << r->body;
    return json::parse(r->body, nullptr, false);
  }
  json post(const std::string& path, const std::string& body, int want = 200) {
    auto r = cli.Post(path.c_str(), body, "application/json");
    EXPECT_TRUE(r) << path;
    if (!r) return json();
    EXPECT_EQ(r->status, want) << path << " " << body << ": " << r->body;
    return json::parse(r->body, nullptr, false);
  }
};

class ServeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    state_ = freshState(::testing::UnitTest::GetInstance()->current_test_info()->name());
    options_ = serveOptions(state_);
    server_ = std::make_unique<serve::Server>(options_);
    port_ = server_->start();
    api_ = std::make_unique<Api>(port_, options_.token);
  }
  void TearDown() override {
    api_.reset();
    server_.reset();
    fs::remove_all(state_);
  }
  void restart() {
    api_.reset();
    server_.reset();
    server_ = std::make_unique<serve::Server>(options_);
    port_ = server_->start();
    api_ = std::make_unique<Api>(port_, options_.token);
  }
  std::string firstEpisode(size_t k = 0) { return api_->get("/api/episodes")["episodes"][k]["id"]; }
  json startSession(const std::string& policy, size_t episode = 0, double epsilon = 1.0) {
    return api_->post("/api/sessions",
                      json{{"episode", firstEpisode(episode)}, {"policy", policy}, {"epsilon", epsilon}}.dump(), 201);
  }
  json answer(const json& state, int label, double seconds = 1.25) {
    return api_->post("/api/sessions/" + state["id"].get<std::string>() + "/answer",
                      json{{"question", state["question"]["number"]}, {"label", label}, {"seconds", seconds}}.dump());
  }

  std::string state_;
  serve::ServeOptions options_;
  std::unique_ptr<serve::Server> server_;
  int port_ = 0;
  std::unique_ptr<Api> api_;
};

}  // namespace

// ---- the token ----

TEST_F(ServeTest, EveryRequestNeedsTheToken) {
  httplib::Client anon("127.0.0.1", port_);
  for (const char* path : {"/", "/index.html", "/app.js", "/api/episodes", "/api/sessions", "/no/such/file"}) {
    auto r = anon.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 401) << path;
    EXPECT_EQ(json::parse(r->body)["field"], "token") << path;
  }
  auto post = anon.Post("/api/sessions", "{}", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 401);
  // A wrong token, as cookie, query or bearer header.
  httplib::Client wrong("127.0.0.1", port_);
  wrong.set_default_headers({{"Cookie", "justask_token=0123456789abcdef0123456789abcdee"}});
  EXPECT_EQ(wrong.Get("/api/episodes")->status, 401);
  EXPECT_EQ(anon.Get("/?token=0123456789abcdef0123456789abcdee")->status, 401);
  EXPECT_EQ(anon.Get("/?token=")->status, 401);
  httplib::Client bearer("127.0.0.1", port_);
  bearer.set_default_headers({{"Authorization", "Bearer nope"}});
  EXPECT_EQ(bearer.Get("/api/episodes")->status, 401);
}

TEST_F(ServeTest, TheTokenInTheUrlSetsTheCookie) {
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port_) + "/?token=" + options_.token);
  httplib::Client anon("127.0.0.1", port_);
  auto r = anon.Get(("/?token=" + options_.token).c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  const std::string cookie = r->get_header_value("Set-Cookie");
  EXPECT_NE(cookie.find("justask_token=" + options_.token), std::string::npos) << cookie;
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos) << cookie;
  EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos) << cookie;
  // The cookie alone then opens everything.
  EXPECT_GE(api_->get("/api/episodes")["episodes"].size(), 4u);
  auto js = api_->cli.Get("/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
}

// ---- static files ----

TEST(ServeStaticFiles, OnlyPlainNamesOfTheAppsFolderAreServed) {
  const std::string root = ::testing::TempDir() + "/justask_static_" + std::to_string(::getpid());
  fs::remove_all(root);
  fs::create_directories(root + "/sub");
  std::ofstream(root + "/index.html") << "<html></html>";
  std::ofstream(root + "/app.js") << "x";
  std::ofstream(root + "/sub/a.css") << "x";
  std::ofstream(root + "/.hidden.js") << "x";
  std::ofstream(root + "/notes.txt") << "x";
  const std::string outside = ::testing::TempDir() + "/justask_static_outside_" + std::to_string(::getpid());
  fs::create_directories(outside);
  std::ofstream(outside + "/secret.js") << "secret";
  fs::create_symlink(outside + "/secret.js", root + "/leak.js");
  fs::create_directory_symlink(outside, root + "/out");
  fs::create_symlink(root + "/app.js", root + "/inside.js");  // a link even within the folder
  EXPECT_EQ(serve::resolveStaticPath(root, "/").value_or(""), fs::canonical(root + "/index.html").string());
  EXPECT_EQ(serve::resolveStaticPath(root, "/app.js").value_or(""), fs::canonical(root + "/app.js").string());
  EXPECT_TRUE(serve::resolveStaticPath(root, "/sub/a.css"));
  for (const char* bad : {"/../x/app.js", "/sub/../app.js", "/./app.js", "//app.js", "/sub//a.css", "/sub/", "/sub",
                          "/.hidden.js", "/notes.txt", "/leak.js", "/out/secret.js", "/inside.js", "/%2e%2e/app.js",
                          "/app.js%00", "/app.js\\", "/C:/app.js", "app.js", "", "/nothing.js", "/etc/passwd",
                          "/sub/a.css/"}) {
    EXPECT_FALSE(serve::resolveStaticPath(root, bad)) << bad;
  }
  EXPECT_EQ(serve::staticContentType("a.html"), "text/html; charset=utf-8");
  EXPECT_EQ(serve::staticContentType("a.txt"), "");
  fs::remove_all(root);
  fs::remove_all(outside);
}

TEST_F(ServeTest, TraversalEncodedAbsoluteAndSymlinkPathsAre404) {
  const std::string cookie = "Cookie: justask_token=" + options_.token + "\r\n";
  auto get = [&](const std::string& target) {
    return rawRequest(port_, "GET " + target + " HTTP/1.1\r\nHost: x\r\n" + cookie + "Connection: close\r\n\r\n");
  };
  EXPECT_EQ(get("/app.js"), 200);
  EXPECT_EQ(get("/"), 200);
  for (const char* bad : {"/../CMakeLists.txt", "/../../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/%2E%2E%2FCMakeLists.txt",
                          "/..%2fserver.cpp", "/%252e%252e/CMakeLists.txt", "//etc/passwd", "/etc/passwd",
                          "/%2fetc%2fpasswd", "/web/../app.js", "/.%2e/CMakeLists.txt", "/app.js/..", "/%00",
                          "/..\\..\\CMakeLists.txt", "/nothing_here.js", "/api/../../CMakeLists.txt"}) {
    std::string reply;
    EXPECT_EQ(rawRequest(port_, std::string("GET ") + bad + " HTTP/1.1\r\nHost: x\r\n" + cookie + "Connection: close\r\n\r\n",
                         &reply),
              404)
        << bad << "\n" << reply.substr(0, 200);
  }
  // An absolute URL in the request line is not a way out either.
  const int absolute = get("http://127.0.0.1/../CMakeLists.txt");
  EXPECT_TRUE(absolute == 404 || absolute == 400) << absolute;
}

TEST_F(ServeTest, NoDirectoryListings) {
  for (const char* path : {"/", "/api/", "/api", "/docs/", "/serve/"}) {
    auto r = api_->cli.Get(path);
    ASSERT_TRUE(r) << path;
    if (std::string(path) == "/") {
      EXPECT_EQ(r->status, 200);
      EXPECT_NE(r->body.find("<title>justask"), std::string::npos);  // index.html, not a listing
    } else {
      EXPECT_EQ(r->status, 404) << path << ": " << r->body;
    }
  }
}

// ---- the body limit ----

TEST_F(ServeTest, BodiesOverTheLimitAre413OnEveryPathBeforeRouting) {
  // The headers alone: the declared length is refused before anything is read or routed, with
  // the token or without (the limit comes first).
  for (const char* path : {"/api/sessions", "/api/sessions/0123456789abcdef/answer", "/app.js", "/nowhere", "/"}) {
    for (const char* method : {"POST", "GET", "PUT"}) {
      for (const bool token : {false, true}) {
        std::string reply;
        const std::string head = std::string(method) + " " + path + " HTTP/1.1\r\nHost: x\r\nContent-Length: " +
                                 std::to_string(options_.bodyLimit + 1) + "\r\n" +
                                 (token ? "Cookie: justask_token=" + options_.token + "\r\n" : "") +
                                 "Connection: close\r\n\r\n";
        EXPECT_EQ(rawRequest(port_, head, &reply), 413) << method << " " << path << "\n" << reply.substr(0, 200);
        EXPECT_NE(reply.find("\"field\":\"body\""), std::string::npos) << reply;
      }
    }
  }
  // A body at the limit is read (and refused for what it says, not for its size).
  const std::string fits(options_.bodyLimit, ' ');
  EXPECT_EQ(api_->post("/api/sessions", fits, 400)["field"], "body");
  // And the server still answers.
  EXPECT_GE(api_->get("/api/episodes")["episodes"].size(), 4u);
}

// ---- headers ----

TEST_F(ServeTest, ContentSecurityPolicyForbidsInlineAndExternalScript) {
  for (const char* path : {"/", "/app.js", "/api/episodes", "/nothing.js"}) {
    auto r = api_->cli.Get(path);
    ASSERT_TRUE(r);
    const std::string csp = r->get_header_value("Content-Security-Policy");
    EXPECT_NE(csp.find("default-src 'none'"), std::string::npos) << path << ": " << csp;
    EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << csp;
    EXPECT_EQ(csp.find("unsafe-inline"), std::string::npos) << csp;
    EXPECT_EQ(csp.find("unsafe-eval"), std::string::npos) << csp;
    EXPECT_EQ(csp.find("http"), std::string::npos) << "no other origin: " << csp;
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
  }
  // The page itself has no inline script or handler and loads nothing from elsewhere.
  const std::string html = readFile(std::string(JUSTASK_SOURCE_DIR) + "/serve/web/index.html");
  EXPECT_TRUE(std::regex_search(html, std::regex(R"(<script src="/app.js")")));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<script(?![^>]*\bsrc=)[^>]*>)"))) << "inline script";
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(\son[a-z]+=)"))) << "inline handler";
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

// ---- bad input ----

TEST_F(ServeTest, BadInputGets4xxJsonNamingTheFieldAndTheServerGoesOn) {
  EXPECT_EQ(api_->get("/api/sessions/0123456789abcdef", 404)["field"], "session");
  EXPECT_EQ(api_->get("/api/sessions/nonsense", 404)["field"], "session");
  EXPECT_EQ(api_->post("/api/sessions/0123456789abcdef/answer", R"({"question":0,"label":1})", 404)["field"], "session");
  EXPECT_EQ(api_->post("/api/sessions", "{not json", 400)["field"], "body");
  EXPECT_EQ(api_->post("/api/sessions", "[1,2]", 400)["field"], "body");
  EXPECT_EQ(api_->post("/api/sessions", R"({"episode": 3})", 400)["field"], "episode");
  EXPECT_EQ(api_->post("/api/sessions", R"({"episode": "no_such_0"})", 404)["field"], "episode");
  const std::string ep = firstEpisode();
  EXPECT_EQ(api_->post("/api/sessions", json{{"episode", ep}, {"policy", "genius"}}.dump(), 400)["field"], "policy");
  EXPECT_EQ(api_->post("/api/sessions", json{{"episode", ep}, {"policy", "mc"}, {"epsilon", 2}}.dump(), 400)["field"],
            "epsilon");
  const json s = startSession("mc");
  ASSERT_EQ(s["status"], "asking") << s.dump();
  const std::string id = s["id"];
  const std::string ans = "/api/sessions/" + id + "/answer";
  EXPECT_EQ(api_->post(ans, "{\"question\": 0, ", 400)["field"], "body");
  EXPECT_EQ(api_->post(ans, R"({"label": 1})", 400)["field"], "question");
  EXPECT_EQ(api_->post(ans, R"({"question": 0})", 400)["field"], "label");
  EXPECT_EQ(api_->post(ans, R"({"question": 0, "label": "one"})", 400)["field"], "label");
  EXPECT_EQ(api_->post(ans, R"({"question": 0, "label": 1, "seconds": -3})", 400)["field"], "seconds");
  EXPECT_EQ(api_->post(ans, R"({"question": 0, "dont_know": "yes"})", 400)["field"], "dont_know");
  // An answer for a question not asked (yet, or long ago), a marker it does not have.
  EXPECT_EQ(api_->post(ans, R"({"question": 1, "label": 1})", 409)["field"], "question");
  EXPECT_EQ(api_->post(ans, R"({"question": -1, "label": 1})", 409)["field"], "question");
  EXPECT_EQ(api_->post(ans, R"({"question": 0, "label": 99})", 422)["field"], "label");
  EXPECT_EQ(api_->post(ans, R"({"question": 0, "label": -2})", 422)["field"], "label");
  EXPECT_EQ(api_->get("/api/sessions/" + id + "/snapshot/5.jpg", 404)["field"], "question");
  EXPECT_EQ(api_->get("/api/nothing", 404)["field"], "path");
  // Nothing of that reached the journal; the session still waits for question 0.
  EXPECT_FALSE(fs::exists(state_ + "/sessions/" + id + ".answers.jsonl"));
  const json again = api_->get("/api/sessions/" + id);
  EXPECT_EQ(again["question"]["number"], 0);
  const json next = answer(again, 1);
  EXPECT_EQ(next["answers"].size(), 1u);
  EXPECT_EQ(api_->post(ans, R"({"question": 0, "label": 1})", 409)["field"], "question");  // answered already
}

// ---- sessions ----

TEST_F(ServeTest, TheAgentFollowsEachAnswerAndTheLogHoldsThem) {
  json s = startSession("mc");
  ASSERT_EQ(s["status"], "asking") << s.dump();
  const std::string id = s["id"];
  auto snap = api_->cli.Get(s["question"]["snapshot"].get<std::string>().c_str());
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->status, 200);
  EXPECT_EQ(snap->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_GT(snap->body.size(), 1000u);
  EXPECT_EQ(s["question"]["markers"].size(), s["question"]["candidates"].size());
  auto pano = api_->cli.Get(s["question"]["panorama"].get<std::string>().c_str());
  ASSERT_TRUE(pano);
  EXPECT_EQ(pano->status, 200);
  // Three moves, each to the candidate answered, then stop.
  std::vector<std::string> expected = {s["question"]["viewpoint"]};
  for (int k = 0; k < 3; ++k) {
    const auto& cands = s["question"]["candidates"];
    ASSERT_FALSE(cands.empty());
    const int label = int(cands.size()) >= 2 && k % 2 == 1 ? 2 : 1;
    const std::string target = cands[size_t(label - 1)]["viewpoint"];
    s = answer(s, label, 0.5 + k);
    ASSERT_EQ(s["status"], "asking") << s.dump();
    EXPECT_EQ(s["question"]["number"], k + 1);
    EXPECT_EQ(s["question"]["viewpoint"], target) << "the agent went elsewhere than answered";
    expected.push_back(target);
    EXPECT_EQ(s["question"]["path"].back(), target);
  }
  s = answer(s, 0, 2.0);
  ASSERT_EQ(s["status"], "finished") << s.dump();
  const json& m = s["summary"];
  EXPECT_EQ(m["questions"], 4);
  EXPECT_EQ(m["qa"].size(), 4u);
  EXPECT_TRUE(m.contains("success"));
  EXPECT_GE(m["distance"].get<double>(), 0.0);
  EXPECT_EQ(m["map"]["agent"].size(), 4u);
  // The log: one record, in the documented format, read as the oracle's is.
  const auto log = tasks::readInteractionLog(state_ + "/interactions.jsonl");
  ASSERT_EQ(log.size(), 1u);
  const auto& r = log[0];
  EXPECT_EQ(r.policy, "mc");
  EXPECT_EQ(r.answeredBy, "person");
  EXPECT_EQ(r.session, id);
  ASSERT_EQ(r.states.size(), 4u);
  for (size_t k = 0; k < 4; ++k) EXPECT_EQ(r.states[k].viewpoint, expected[k]);
  ASSERT_EQ(r.questions.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(r.questions[k].step, int(k));
    EXPECT_DOUBLE_EQ(r.questions[k].answerSeconds, k < 3 ? 0.5 + double(k) : 2.0);
    EXPECT_EQ(r.questions[k].answer, k < 3 ? expected[k + 1] : expected[3]);
  }
  EXPECT_EQ(r.questions[3].answerLabel, 0);
  const auto graphs = navgraph::NavGraphSet::load(justask::testing::serveData().dataset + "/connectivity");
  const auto aug = tasks::augmentedTasks(log, 0, &graphs);  // what `tasks augment --log` makes
  if (r.reachedGoal.value_or(false)) {
    ASSERT_EQ(aug.tasks().size(), 1u);
    EXPECT_EQ(aug.tasks()[0].path, expected);
  } else {
    EXPECT_TRUE(aug.tasks().empty());
  }
  // The journal: one fsync'd line per answer.
  std::ifstream journal(state_ + "/sessions/" + id + ".answers.jsonl");
  int lines = 0;
  for (std::string line; std::getline(journal, line); ++lines) EXPECT_EQ(json::parse(line)["question"], lines);
  EXPECT_EQ(lines, 4);
}

TEST_F(ServeTest, ASessionResumesAfterARestart) {
  json s = startSession("mc");
  const std::string id = s["id"];
  s = answer(s, 1);
  s = answer(s, 1);
  ASSERT_EQ(s["status"], "asking");
  const json before = s["question"];
  restart();
  const json list = api_->get("/api/sessions")["sessions"];
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["id"], id);
  EXPECT_EQ(list[0]["answers"], 2);
  const json after = api_->get("/api/sessions/" + id);
  ASSERT_EQ(after["status"], "asking") << after.dump();
  EXPECT_EQ(after["question"]["number"], 2);
  EXPECT_EQ(after["question"]["viewpoint"], before["viewpoint"]);
  EXPECT_EQ(after["question"]["path"], before["path"]);
  EXPECT_EQ(after["answers"].size(), 2u);
  const json done = answer(after, 0);
  EXPECT_EQ(done["status"], "finished");
  // Restarted again: finished, and logged once.
  restart();
  EXPECT_EQ(api_->get("/api/sessions/" + id)["status"], "finished");
  EXPECT_EQ(tasks::readInteractionLog(state_ + "/interactions.jsonl").size(), 1u);
}

// What a kill leaves: a torn last line in the journal and in the interaction log (cut off at
// start, so the next record is not glued to it), and a record appended without its .logged
// mark (the log's session field says it is logged: never twice).
TEST_F(ServeTest, TornLinesAndAMissingLoggedMarkAfterAKill) {
  json s = startSession("mc");
  const std::string id = s["id"];
  s = answer(s, 1);
  ASSERT_EQ(s["status"], "asking");
  const std::string journal = state_ + "/sessions/" + id + ".answers.jsonl";
  std::ofstream(journal, std::ios::app) << "{\"question\": 1, \"la";
  restart();
  json after = api_->get("/api/sessions/" + id);
  ASSERT_EQ(after["status"], "asking") << after.dump();
  EXPECT_EQ(after["question"]["number"], 1);
  after = answer(after, 1);
  EXPECT_EQ(api_->get("/api/sessions")["sessions"][0]["answers"], 2) << "the answer after the torn line was lost";
  while (after["status"] == "asking") after = answer(after, 0);
  ASSERT_EQ(after["status"], "finished");
  // Killed after the log's append, before the mark; and a torn line from another writer.
  std::filesystem::remove(state_ + "/sessions/" + id + ".logged");
  std::ofstream(state_ + "/interactions.jsonl", std::ios::app) << "{\"instr_id\": \"torn";
  restart();
  EXPECT_EQ(api_->get("/api/sessions/" + id)["status"], "finished");
  EXPECT_EQ(tasks::readInteractionLog(state_ + "/interactions.jsonl").size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(state_ + "/sessions/" + id + ".logged"));
}

TEST_F(ServeTest, SeveralSessionsAtOnce) {
  std::vector<json> sessions;
  for (size_t k = 0; k < 3; ++k) sessions.push_back(startSession(k == 2 ? "person" : "mc", k));
  std::vector<std::thread> people;
  std::vector<int> finished(3, 0);
  for (size_t k = 0; k < 3; ++k) {
    people.emplace_back([&, k] {
      Api mine(port_, options_.token);
      json s = sessions[k];
      for (int q = 0; q < 3 && s["status"] == "asking"; ++q) {
        s = mine.post("/api/sessions/" + s["id"].get<std::string>() + "/answer",
                      json{{"question", s["question"]["number"]}, {"label", q < 2 ? 1 : 0}}.dump());
      }
      finished[k] = s["status"] == "finished";
    });
  }
  for (auto& t : people) t.join();
  EXPECT_EQ(finished, (std::vector<int>{1, 1, 1}));
  const auto log = tasks::readInteractionLog(state_ + "/interactions.jsonl");
  EXPECT_EQ(log.size(), 3u);
  for (const auto& r : log) EXPECT_EQ(r.questions.size(), 3u) << r.instrId;
}

TEST_F(ServeTest, OpenSessionsAreCappedAndAFinishedOneFreesItsPlace) {
  options_.maxOpenSessions = 2;
  restart();
  json a = startSession("mc", 0);
  startSession("mc", 1);
  const json refused = api_->post("/api/sessions", json{{"episode", firstEpisode(2)}, {"policy", "mc"}}.dump(), 429);
  EXPECT_EQ(refused["field"], "session");
  EXPECT_NE(refused["error"].get<std::string>().find("--max-sessions"), std::string::npos) << refused.dump();
  EXPECT_EQ(api_->get("/api/sessions")["sessions"].size(), 2u);  // nothing half-made
  while (a["status"] == "asking") a = answer(a, 0);
  ASSERT_EQ(a["status"], "finished") << a.dump();
  startSession("mc", 2);
}

TEST_F(ServeTest, APersonAsTheAgentAndTheOtherPolicies) {
  json p = startSession("person");
  ASSERT_EQ(p["status"], "asking");
  EXPECT_FALSE(p["question"]["dont_know"].get<bool>());
  EXPECT_EQ(api_->post("/api/sessions/" + p["id"].get<std::string>() + "/answer",
                       json{{"question", 0}, {"dont_know", true}}.dump(), 422)["field"],
            "dont_know");
  p = answer(p, 1);
  EXPECT_EQ(p["question"]["number"], 1);
  // MC: "I don't know" lets the agent go on with its own choice.
  json mc = startSession("mc", 1);
  mc = api_->post("/api/sessions/" + mc["id"].get<std::string>() + "/answer", json{{"question", 0}, {"dont_know", true}}.dump());
  EXPECT_TRUE(mc["answers"][0]["dont_know"].get<bool>());
  // The base agent never asks: straight to the summary.
  const json base = startSession("base", 2);
  EXPECT_EQ(base["status"], "finished") << base.dump();
  EXPECT_EQ(base["summary"]["questions"], 0);
  // The ASA (untrained here) either asks or finishes; both are valid states.
  const json asa = startSession("asa", 3);
  EXPECT_TRUE(asa["status"] == "asking" || asa["status"] == "finished") << asa.dump();
}

TEST(ServeOptionsTest, BindsToLoopbackByDefaultAndRefusesAShortToken) {
  serve::ServeOptions o;
  EXPECT_EQ(o.host, "127.0.0.1");
  EXPECT_LE(o.bodyLimit, 64u * 1024u);
  auto bad = serveOptions(freshState("short_token"));
  bad.token = "short";
  EXPECT_THROW(serve::Server server(bad), justask::InvalidArgument);
}
