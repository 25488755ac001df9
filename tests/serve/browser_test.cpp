// The asking page in a real headless browser (Debian's chromium through the DevTools protocol,
// tests/serve/browser_client.py): three episodes' questions answered by clicking markers and
// pressing keys; the agent followed each answer; the log holds them; a restarted server resumes
// the session the page reopens. Skips, saying why, where chromium or /usr/bin/python3 is missing.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "justask/core/file_util.h"
#include "justask/serve/server.h"
#include "justask/tasks/exploration.h"
#include "serve/serve_fixture.h"
// After Eigen: <resolv.h> (through httplib) defines a macro `_res` that Eigen uses as a name.
#include <httplib.h>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace justask;

namespace {

std::string findChromium() {
  if (const char* env = std::getenv("JUSTASK_CHROMIUM")) return env;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(p)) return p;
  }
  return "";
}

// Runs the browser client; its exit code, with its stderr in `err`.
int runClient(const std::string& chromium, const std::string& url, const std::string& out, const std::string& args,
              std::string& err) {
  const std::string script = std::string(JUSTASK_SOURCE_DIR) + "/tests/serve/browser_client.py";
  const std::string log = out + "/client.log";
  const std::string cmd = "timeout 300 /usr/bin/python3 '" + script + "' --chromium '" + chromium + "' --url '" + url +
                          "' --out '" + out + "' " + args + " > '" + log + "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(ServeBrowser, AnswersThreeEpisodesByClicksAndKeysAndResumesAfterARestart) {
  const std::string chromium = findChromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh installs it)";
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 is missing (it drives chromium)";
  const std::string state = ::testing::TempDir() + "/justask_browser_" + std::to_string(::getpid());
  const std::string out = state + "_out";
  fs::remove_all(state);
  fs::remove_all(out);
  fs::create_directories(out);
  serve::ServeOptions o = justask::testing::serveOptions(state);
  o.viewWidth = 480;  // the README's screenshot: a 960-pixel strip above a 480x360 view
  o.viewHeight = 360;
  o.panoramaWidth = 1024;

  json answered;
  std::string session;
  {
    serve::Server server(o);
    server.start();
    std::vector<std::string> eps;
    {
      httplib::Client cli("127.0.0.1", std::stoi(server.url().substr(server.url().rfind(':') + 1)));
      cli.set_default_headers({{"Authorization", "Bearer " + server.token()}});
      const json list = json::parse(cli.Get("/api/episodes")->body)["episodes"];
      ASSERT_GE(list.size(), 3u);
      for (size_t k = 0; k < 3; ++k) eps.push_back(list[k * (list.size() / 3)]["id"]);
    }
    std::string err;
    ASSERT_EQ(runClient(chromium, server.url(), out, "answer --episodes " + eps[0] + "," + eps[1] + "," + eps[2], err), 0)
        << err;
    answered = json::parse(readFile(out + "/answer.json"));
    server.stop();
  }
  EXPECT_TRUE(answered["errors"].empty()) << "the page logged errors (CSP?): " << answered["errors"].dump();
  ASSERT_EQ(answered["episodes"].size(), 3u);
  // Episodes 1 and 2: finished after three answers (marker click, number key, 0 = stop).
  const auto log = tasks::readInteractionLog(state + "/interactions.jsonl");
  ASSERT_EQ(log.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const json& ep = answered["episodes"][i];
    EXPECT_EQ(ep["summary"]["questions"], 3);
    EXPECT_EQ(ep["summary"]["rows"], 3);
    const auto& rec = log[i];
    EXPECT_EQ(rec.instrId, ep["episode"]);
    EXPECT_EQ(rec.session, ep["session"]);
    ASSERT_EQ(rec.questions.size(), 3u);
    ASSERT_EQ(rec.states.size(), 3u);  // two moves, then stop
    for (size_t k = 0; k < 3; ++k) {
      const json& a = ep["answers"][k];
      const auto& q = rec.questions[k];
      EXPECT_EQ(q.viewpoint, a["at"]) << "question " << k;
      EXPECT_EQ(q.answerLabel, a["label"]) << "question " << k;
      EXPECT_EQ(q.answer, a["target"]) << "question " << k;
      EXPECT_GE(q.answerSeconds, 0.0);
      // The agent followed the answer: the next state is the marker's viewpoint (or it stopped).
      if (k < 2) {
        EXPECT_EQ(rec.states[k + 1].viewpoint, a["target"].get<std::string>()) << "question " << k;
      }
    }
  }
  // Episode 3 was left at its second question: restart the server, the page resumes it.
  session = answered["episodes"][2]["session"];
  const json left = answered["episodes"][2]["left_at"];
  {
    serve::Server server(o);
    server.start();
    std::string err;
    ASSERT_EQ(runClient(chromium, server.url(), out, "resume --session " + session, err), 0) << err;
    server.stop();
  }
  const json resumed = json::parse(readFile(out + "/resume.json"));
  EXPECT_TRUE(resumed["errors"].empty()) << resumed["errors"].dump();
  EXPECT_EQ(resumed["resumed"]["id"], session);
  EXPECT_EQ(resumed["resumed"]["question"]["number"], 1);
  EXPECT_EQ(resumed["resumed"]["question"]["viewpoint"], left["viewpoint"]);
  EXPECT_EQ(resumed["resumed"]["question"]["path"], left["path"]);
  EXPECT_EQ(resumed["final"]["status"], "finished");
  const auto all = tasks::readInteractionLog(state + "/interactions.jsonl");
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[2].session, session);
  EXPECT_EQ(all[2].questions.size(), 2u);
  EXPECT_EQ(all[2].questions[0].answer, answered["episodes"][2]["answers"][0]["target"].get<std::string>());
  // The page's screenshots (the README's is docs/images/serve_page.png, made from page.png).
  EXPECT_GT(fs::file_size(out + "/page.png"), 10000u);
  EXPECT_GT(fs::file_size(out + "/summary.png"), 5000u);
  std::cout << "screenshots: " << out << "/page.png, " << out << "/summary.png\n";
  fs::remove_all(state);
}
