#pragma once
// The web app's API replies and the checks of its request bodies (docs/SERVE.md), apart from
// the sessions so that they can be tested and fuzzed alone (fuzz/targets.cpp).

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <variant>

namespace justask::serve {

/// An API reply: HTTP status and JSON body. Errors are {"error": text, "field": name}.
struct Reply {
  int status = 200;
  nlohmann::json body;
};

/// A 4xx reply naming the offending field.
Reply errorReply(int status, const std::string& field, const std::string& message);

/// POST /api/sessions's body: {"episode": id, "policy": "asa" | "mc" | "base" | "person"
/// (default asa), "epsilon": MC's threshold in [0, 1] (default the server's)}.
struct CreateRequest {
  std::string episode;
  std::string policy = "asa";
  std::optional<double> epsilon;
};
/// POST /api/sessions/ID/answer's body: {"question": n (from 0), "label": marker (0 = stop), or
/// "dont_know": true, "seconds": answer time in [0, 86400)}.
struct AnswerRequest {
  int question = 0;
  int label = 0;
  bool dontKnow = false;
  double seconds = -1;  ///< -1 = not given (the server's clock is used)
};
/// The checked request (types, and integers within int before narrowing), or the 400 reply
/// naming the field that is wrong; whether the question is the one asked and the label one of
/// its markers is the session's check. The fuzz harnesses call these with any bytes.
std::variant<CreateRequest, Reply> parseCreateRequest(const std::string& body);
std::variant<AnswerRequest, Reply> parseAnswerRequest(const std::string& body);

}  // namespace justask::serve
