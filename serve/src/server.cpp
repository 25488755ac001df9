#include "justask/serve/server.h"

#include <httplib.h>

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <thread>
#include <vector>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/string_util.h"
#include "justask/serve/static_files.h"
#include "sessions.h"

namespace justask::serve {

namespace fs = std::filesystem;

namespace {

// No script but the app's own files, no other origin, no framing, no plugins.
constexpr const char* kCsp =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; connect-src 'self'; "
    "base-uri 'none'; form-action 'none'; frame-ancestors 'none'";
constexpr const char* kCookie = "justask_token";

std::string randomToken() {
  std::random_device rd;
  static const char* kHex = "0123456789abcdef";
  std::string s;
  for (int i = 0; i < 32; ++i) s += kHex[rd() % 16];
  return s;
}

// Equal without an early exit (the time does not tell how much of a guess was right).
bool sameSecret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// The value of cookie `name` in a Cookie header ("" = none).
std::string cookieValue(const std::string& header, const std::string& name) {
  for (std::string part : splitList(header, ';')) {
    const size_t b = part.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    part = part.substr(b);
    if (part.compare(0, name.size() + 1, name + "=") == 0) return part.substr(name.size() + 1);
  }
  return "";
}

void sendJson(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void sendReply(httplib::Response& res, const Reply& r) { sendJson(res, r.status, r.body); }

}  // namespace

std::string findWebRoot() {
  std::vector<std::string> tried;
  if (const char* env = std::getenv("JUSTASK_WEB")) tried.push_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tried.push_back((exe.parent_path() / "../serve/web").lexically_normal().string());
    tried.push_back((exe.parent_path() / "../../serve/web").lexically_normal().string());
  }
#ifdef JUSTASK_SERVE_WEB_DIR
  tried.push_back(JUSTASK_SERVE_WEB_DIR);
#endif
  for (const auto& p : tried) {
    if (fs::is_regular_file(fs::path(p) / "index.html", ec)) return fs::canonical(p, ec).string();
  }
  throw IoError("the web app's folder (serve/web with index.html) was not found; tried " + joinList(tried) +
                " (set JUSTASK_WEB, or pass --web)");
}

struct Server::Impl {
  ServeOptions o;
  std::string web;
  std::unique_ptr<SessionManager> sessions;
  httplib::Server http;
  std::thread thread;
  int port = 0;
  bool started = false;

  explicit Impl(ServeOptions options) : o(std::move(options)) {
    if (o.token.empty()) o.token = randomToken();
    if (o.token.size() < 16) throw InvalidArgument("serve: the token must have at least 16 characters");
    web = o.web.empty() ? findWebRoot() : o.web;
    if (!fs::is_regular_file(fs::path(web) / "index.html")) throw IoError(web + ": no index.html (the web app's folder)");
    sessions = std::make_unique<SessionManager>(o);
    routes();
  }

  // Whether the request carries the token (cookie, ?token= or a bearer header); a valid
  // ?token= sets the cookie.
  bool authorised(const httplib::Request& req, httplib::Response& res) const {
    if (sameSecret(cookieValue(req.get_header_value("Cookie"), kCookie), o.token)) return true;
    const std::string auth = req.get_header_value("Authorization");
    if (auth.compare(0, 7, "Bearer ") == 0 && sameSecret(auth.substr(7), o.token)) return true;
    if (req.has_param("token") && sameSecret(req.get_param_value("token"), o.token)) {
      res.set_header("Set-Cookie", std::string(kCookie) + "=" + o.token + "; Path=/; HttpOnly; SameSite=Strict");
      return true;
    }
    return false;
  }

  void routes() {
    http.set_payload_max_length(o.bodyLimit);
    http.set_keep_alive_max_count(1000);
    // Before routing (and before a body is read): the body limit, then the token.
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      const std::string length = req.get_header_value("Content-Length");
      if (!length.empty()) {
        char* end = nullptr;
        const unsigned long long n = std::strtoull(length.c_str(), &end, 10);
        if (end == length.c_str() || *end != '\0' || n > o.bodyLimit) {
          sendJson(res, 413, {{"error", "request body over " + std::to_string(o.bodyLimit) + " bytes"}, {"field", "body"}});
          res.set_header("Connection", "close");
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      if (!authorised(req, res)) {
        sendJson(res, 401, {{"error", "missing or wrong access token (open the URL justask serve printed)"}, {"field", "token"}});
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    http.set_post_routing_handler([](const httplib::Request& req, httplib::Response& res) {
      res.set_header("Content-Security-Policy", kCsp);
      res.set_header("X-Content-Type-Options", "nosniff");
      res.set_header("Referrer-Policy", "no-referrer");
      res.set_header("X-Frame-Options", "DENY");
      if (req.path.compare(0, 5, "/api/") == 0) res.set_header("Cache-Control", "no-store");
    });
    // Every error has a JSON body (the handlers' own are kept).
    http.set_error_handler([](const httplib::Request&, httplib::Response& res) {
      if (res.body.empty()) {
        const char* what = res.status == 404 ? "not found" : res.status == 413 ? "request body too large" : "bad request";
        sendJson(res, res.status, {{"error", what}, {"field", res.status == 413 ? "body" : "path"}});
      }
    });
    http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
      std::string what = "internal error";
      try {
        if (ep) std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      sendJson(res, 500, {{"error", what}, {"field", "server"}});
    });

    http.Get("/api/episodes", [this](const httplib::Request&, httplib::Response& res) { sendReply(res, sessions->episodes()); });
    http.Get("/api/sessions", [this](const httplib::Request&, httplib::Response& res) { sendReply(res, sessions->sessions()); });
    http.Post("/api/sessions", [this](const httplib::Request& req, httplib::Response& res) {
      sendReply(res, sessions->create(req.body));
    });
    http.Get(R"(/api/sessions/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
      sendReply(res, sessions->state(req.matches[1]));
    });
    http.Post(R"(/api/sessions/([^/]+)/answer)", [this](const httplib::Request& req, httplib::Response& res) {
      sendReply(res, sessions->answer(req.matches[1], req.body));
    });
    http.Get(R"(/api/sessions/([^/]+)/snapshot/([0-9]{1,6})\.jpg)", [this](const httplib::Request& req, httplib::Response& res) {
      std::string jpeg;
      if (!sessions->snapshot(req.matches[1], std::stoi(req.matches[2]), jpeg)) {
        return sendReply(res, errorReply(404, "question", "no such question is being asked in this session"));
      }
      res.set_content(jpeg, "image/jpeg");
    });
    http.Get(R"(/api/sessions/([^/]+)/panorama\.jpg)", [this](const httplib::Request& req, httplib::Response& res) {
      std::string jpeg;
      if (!sessions->panorama(req.matches[1], jpeg)) {
        return sendReply(res, errorReply(404, "session", "no such session, or it is not at a viewpoint now"));
      }
      res.set_content(jpeg, "image/jpeg");
    });
    // The page's files, from its folder only.
    http.Get(R"(/.*)", [this](const httplib::Request& req, httplib::Response& res) {
      if (req.path.compare(0, 5, "/api/") == 0) return sendReply(res, errorReply(404, "path", "no such API endpoint"));
      const auto file = resolveStaticPath(web, req.path);
      if (!file) return sendReply(res, errorReply(404, "path", "not found"));
      res.set_content(readFile(*file), staticContentType(*file).c_str());
    });
  }
};

Server::Server(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

Server::~Server() { stop(); }

int Server::start() {
  Impl& m = *impl_;
  if (m.started) return m.port;
  m.http.new_task_queue = [n = m.o.threads] { return new httplib::ThreadPool(size_t(std::max(2, n))); };
  if (m.o.port == 0) {
    m.port = m.http.bind_to_any_port(m.o.host);
  } else {
    m.port = m.http.bind_to_port(m.o.host, m.o.port) ? m.o.port : -1;
  }
  if (m.port <= 0) throw IoError("serve: cannot listen on " + m.o.host + ":" + std::to_string(m.o.port));
  m.started = true;
  auto ended = std::make_shared<std::atomic<bool>>(false);
  m.thread = std::thread([&m, ended] {
    m.http.listen_after_bind();
    *ended = true;
  });
  // Returns once the accept loop runs: httplib's stop() before that does nothing, and the loop
  // would then never end (a server started and stopped at once hung in its destructor).
  while (!m.http.is_running() && !*ended) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return m.port;
}

void Server::stop() {
  Impl& m = *impl_;
  if (m.started) {
    m.http.stop();
    if (m.thread.joinable()) m.thread.join();
    m.started = false;
  }
  m.sessions->shutdown();
}

void Server::wait() {
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::string Server::url() const {
  return "http://" + impl_->o.host + ":" + std::to_string(impl_->port) + "/?token=" + impl_->o.token;
}

const std::string& Server::token() const { return impl_->o.token; }
const ServeOptions& Server::options() const { return impl_->o; }

void runServe(const ServeOptions& options) {
  // SIGINT / SIGTERM are waited for here (blocked before any thread starts, so every thread
  // inherits the mask), then the server stops cleanly.
  sigset_t stopSignals;
  sigemptyset(&stopSignals);
  sigaddset(&stopSignals, SIGINT);
  sigaddset(&stopSignals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);
  Server server(options);
  server.start();
  if (options.host != "127.0.0.1" && options.host != "localhost") {
    std::cerr << "warning: serving on " << options.host
              << ", not 127.0.0.1: anyone who can reach this address and has the URL can answer\n";
  }
  std::cout << "justask serve: " << server.url() << "\n"
            << "  sessions and the interaction log in " << options.state << "/ (Ctrl-C stops; sessions resume)\n"
            << std::flush;
  int sig = 0;
  sigwait(&stopSignals, &sig);
  std::cout << "justask serve: stopping\n" << std::flush;
  server.stop();
}

}  // namespace justask::serve
