#include "justask/serve/api_requests.h"

#include <limits>

#include "justask/core/json_util.h"

namespace justask::serve {

using nlohmann::json;

Reply errorReply(int status, const std::string& field, const std::string& message) {
  return {status, json{{"error", message}, {"field", field}}};
}

std::variant<CreateRequest, Reply> parseCreateRequest(const std::string& body) {
  const json j = json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return errorReply(400, "body", "the body is not a JSON object");
  if (!j.contains("episode") || !j["episode"].is_string()) {
    return errorReply(400, "episode", "'episode' must be an episode id (a string)");
  }
  CreateRequest r;
  r.episode = j["episode"].get<std::string>();
  if (j.contains("policy")) {
    if (!j["policy"].is_string()) return errorReply(400, "policy", "'policy' must be a string");
    r.policy = j["policy"].get<std::string>();
  }
  if (r.policy != "asa" && r.policy != "mc" && r.policy != "base" && r.policy != "person") {
    return errorReply(400, "policy", "policy must be asa, mc, base or person, got '" + r.policy.substr(0, 40) + "'");
  }
  if (j.contains("epsilon")) {
    if (!j["epsilon"].is_number() || !(j["epsilon"].get<double>() >= 0 && j["epsilon"].get<double>() <= 1)) {
      return errorReply(400, "epsilon", "'epsilon' must be a number in [0, 1]");
    }
    r.epsilon = j["epsilon"].get<double>();
  }
  return r;
}

std::variant<AnswerRequest, Reply> parseAnswerRequest(const std::string& body) {
  const json j = json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return errorReply(400, "body", "the body is not a JSON object");
  AnswerRequest r;
  // Integers are range-checked before narrowing (question 2^32 is not question 0); which
  // question and which marker are the session's to check (409, 422).
  constexpr int64_t kMin = std::numeric_limits<int>::min(), kMax = std::numeric_limits<int>::max();
  if (!j.contains("question") || !isIntegerIn(j["question"], kMin, kMax)) {
    return errorReply(400, "question", "'question' must be the number of the question answered (an integer)");
  }
  r.question = j["question"].get<int>();
  if (j.contains("dont_know")) {
    if (!j["dont_know"].is_boolean()) return errorReply(400, "dont_know", "'dont_know' must be true or false");
    r.dontKnow = j["dont_know"].get<bool>();
  }
  if (!r.dontKnow) {
    if (!j.contains("label") || !isIntegerIn(j["label"], kMin, kMax)) {
      return errorReply(400, "label", "'label' must be a marker number (an integer, 0 = stop here)");
    }
    r.label = j["label"].get<int>();
  }
  if (j.contains("seconds")) {
    if (!j["seconds"].is_number() || !(j["seconds"].get<double>() >= 0 && j["seconds"].get<double>() < 86400)) {
      return errorReply(400, "seconds", "'seconds' must be a number of seconds in [0, 86400)");
    }
    r.seconds = j["seconds"].get<double>();
  }
  return r;
}

}  // namespace justask::serve
