// The layering rules of docs/ARCHITECTURE.md, checked on the source tree: no module includes
// the headers of a module above it, only agent/ and train/ include torch, only renderer/
// includes GL/EGL/OSMesa headers, and only scene/ and renderer/ include Embree.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Module folders, bottom to top. bench and app are both top level: bench may include
// anything below app, app may include bench. python (the pybind11 modules) sits beside app:
// it may include every library module but not app; nothing includes it. fuzz (the fuzz
// harnesses) sits beside them on the same terms.
const std::vector<std::string>& modules() {
  static const std::vector<std::string> kModules = {"core",  "scene", "navgraph", "tasks", "renderer", "features",
                                                    "agent", "train", "serve",    "bench", "app",
                                                    "python", "fuzz"};
  return kModules;
}

// Layer of a module folder (0 = core), or -1 when it is not one.
int layerOf(const std::string& module) {
  const auto& m = modules();
  const auto it = std::find(m.begin(), m.end(), module);
  return it == m.end() ? -1 : int(it - m.begin());
}

// Whether `module` may include the headers of the lower module `other`. Every lower module,
// except that the renderer stands on the scene alone: it knows neither graphs nor tasks
// (callers hand it plain positions and labels), and navgraph knows no tasks.
bool mayInclude(const std::string& module, const std::string& other) {
  if (module == "renderer" && (other == "navgraph" || other == "tasks")) return false;
  if ((module == "python" || module == "fuzz") && (other == "app" || other == "python")) return false;
  return layerOf(other) <= layerOf(module);
}

bool isSourceFile(const fs::path& p) {
  static const std::vector<std::string> kExt = {".h", ".hpp", ".hh", ".cpp", ".cc", ".cxx", ".inl"};
  return std::find(kExt.begin(), kExt.end(), p.extension().string()) != kExt.end();
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// Every source file under <root>/<module>/ for each module folder, sorted.
std::vector<fs::path> moduleSourceFiles(const std::string& root) {
  std::vector<fs::path> files;
  for (const auto& module : modules()) {
    const fs::path dir = fs::path(root) / module;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (it->is_regular_file(ec) && isSourceFile(it->path())) files.push_back(it->path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Why `header` may not be included from `module`, or "" when it may.
std::string backendViolation(const std::string& module, const std::string& header) {
  const bool torch = startsWith(header, "torch/") || startsWith(header, "ATen/") ||
                     startsWith(header, "c10/");
  if (torch && module != "agent" && module != "train") {
    return "torch is included only in agent/ and train/";
  }
  const bool gl = startsWith(header, "GL/") || startsWith(header, "EGL/") ||
                  startsWith(header, "GLES") || startsWith(header, "OSMesa/");
  if (gl && module != "renderer") return "GL/EGL/OSMesa are included only in renderer/";
  // Embree: the scene's ray queries and the ray-cast renderer.
  const bool embree = startsWith(header, "embree3/") || startsWith(header, "embree4/");
  if (embree && module != "scene" && module != "renderer") {
    return "Embree is included only in scene/ and renderer/";
  }
  return "";
}

// Layering violations under `root`, one "file:line: includes ... (...)" per offending
// #include; file paths are relative to root. The tests/ folder is not scanned.
std::vector<std::string> findUpwardIncludes(const std::string& root) {
  static const std::regex kInclude(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::vector<std::string> findings;
  for (const fs::path& file : moduleSourceFiles(root)) {
    const fs::path rel = fs::relative(file, root);
    const std::string module = rel.begin()->string();
    const int layer = layerOf(module);
    std::ifstream in(file);
    std::string line;
    for (int lineNo = 1; std::getline(in, line); ++lineNo) {
      std::smatch m;
      if (!std::regex_search(line, m, kInclude)) continue;
      const std::string header = m[2].str();
      const std::string where = rel.generic_string() + ":" + std::to_string(lineNo) + ": includes ";
      if (startsWith(header, "justask/")) {
        const std::string rest = header.substr(8);
        const std::string other = rest.substr(0, rest.find('/'));
        const int otherLayer = layerOf(other);
        if (otherLayer > layer) {
          findings.push_back(where + "justask/" + other + " (layer above " + module + ")");
        } else if (otherLayer >= 0 && !mayInclude(module, other)) {
          findings.push_back(where + "justask/" + other + " (" + module + " does not depend on " + other + ")");
        }
        continue;
      }
      const std::string why = backendViolation(module, header);
      if (!why.empty()) {
        const std::string quoted = m[1].str() == "<" ? "<" + header + ">" : "\"" + header + "\"";
        findings.push_back(where + quoted + " (" + why + ", not in " + module + "/)");
      }
    }
  }
  return findings;
}

// Source text with comments and string / character literals blanked (newlines kept), so that
// braces are counted only where they are code.
std::string codeOnly(const std::string& src) {
  std::string out = src;
  enum { Code, Line, Block, Str, Chr } st = Code;
  for (size_t i = 0; i < out.size(); ++i) {
    const char c = out[i], n = i + 1 < out.size() ? out[i + 1] : '\0';
    switch (st) {
      case Code:
        if (c == '/' && n == '/') st = Line;
        else if (c == '/' && n == '*') st = Block;
        else if (c == '"') st = Str;
        else if (c == '\'') st = Chr;
        else continue;
        if (st == Line || st == Block) out[i] = ' ';
        continue;
      case Line:
        if (c == '\n') st = Code;
        else out[i] = ' ';
        continue;
      case Block:
        if (c == '*' && n == '/') out[i] = out[i + 1] = ' ', ++i, st = Code;
        else if (c != '\n') out[i] = ' ';
        continue;
      case Str:
      case Chr:
        if (c == '\\') out[i] = ' ', out[i + 1] = out[i + 1] == '\n' ? '\n' : ' ', ++i;
        else if ((st == Str && c == '"') || (st == Chr && c == '\'')) st = Code;
        else if (c != '\n') out[i] = ' ';
        continue;
    }
  }
  return out;
}

// Functions (and member functions) defined in `file` whose body spans more than `maxLines`
// lines, as "file:line: function of N lines". A body is a brace block whose head ends with a
// parameter list (and qualifiers); lambdas and blocks inside it count as its lines.
std::vector<std::string> longFunctions(const fs::path& file, const std::string& shown, int maxLines) {
  static const std::regex kFunctionHead(R"(\)\s*(const|override|final|noexcept|mutable|\s)*(->\s*[\w:<>, ]+)?\s*$)");
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string code = codeOnly(ss.str());
  std::vector<std::string> findings;
  struct Open {
    bool function;
    int line;
  };
  std::vector<Open> stack;
  int line = 1, functionDepth = 0;
  size_t headStart = 0;
  for (size_t i = 0; i < code.size(); ++i) {
    const char c = code[i];
    if (c == '\n') ++line;
    if (c == ';' || c == '}') headStart = i + 1;
    if (c == '{') {
      const bool fn = functionDepth == 0 && std::regex_search(code.substr(headStart, i - headStart), kFunctionHead);
      stack.push_back({fn, line});
      if (fn || functionDepth > 0) ++functionDepth;
      headStart = i + 1;
    } else if (c == '}' && !stack.empty()) {
      const Open o = stack.back();
      stack.pop_back();
      if (functionDepth > 0) --functionDepth;
      const int n = line - o.line + 1;
      if (o.function && n > maxLines) {
        findings.push_back(shown + ":" + std::to_string(o.line) + ": function of " + std::to_string(n) + " lines");
      }
    }
  }
  return findings;
}

// app/ holds only flag parsing and calls into the libraries: no function there is longer
// than `maxLines` (the work a command does is a library function with its own tests).
std::vector<std::string> longAppFunctions(const std::string& root, int maxLines) {
  std::vector<std::string> findings;
  for (const fs::path& file : moduleSourceFiles(root)) {
    const fs::path rel = fs::relative(file, root);
    if (rel.begin()->string() != "app") continue;
    for (auto& f : longFunctions(file, rel.generic_string(), maxLines)) findings.push_back(std::move(f));
  }
  return findings;
}

std::string joinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += "  " + l + "\n";
  return s;
}

// A fake source tree in a fresh temporary folder.
class FakeTree {
 public:
  FakeTree() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::path(::testing::TempDir()) /
            ("justask_layering_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  ~FakeTree() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  void write(const std::string& rel, const std::string& content) {
    const fs::path p = root_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << content;
  }
  std::string root() const { return root_.string(); }

 private:
  fs::path root_;
};

bool contains(const std::vector<std::string>& findings, const std::string& text) {
  return std::any_of(findings.begin(), findings.end(),
                     [&](const std::string& f) { return f.find(text) != std::string::npos; });
}

// A tree that follows every rule: downward and same-layer includes, backends where allowed.
void writeCleanTree(FakeTree& t) {
  t.write("core/include/justask/core/a.h", "#pragma once\n#include <string>\n");
  t.write("core/src/a.cpp", "#include \"justask/core/a.h\"\n#include <vector>\n");
  t.write("scene/src/s.cpp", "#include \"justask/core/a.h\"\n#include \"justask/scene/s.h\"\n");
  t.write("navgraph/include/justask/navgraph/g.h",
          "#pragma once\n#include \"justask/scene/s.h\"\n#include <justask/core/a.h>\n");
  t.write("renderer/src/gl.cpp",
          "#include <GL/osmesa.h>\n#include <EGL/egl.h>\n#include <GLES3/gl3.h>\n"
          "#include <embree3/rtcore.h>\n#include \"justask/scene/s.h\"\n");
  t.write("tasks/src/t.cpp", "#include \"justask/navgraph/g.h\"\n#include \"justask/tasks/t.h\"\n");
  t.write("features/src/f.cc", "#include \"justask/renderer/r.h\"\n#include \"justask/tasks/t.h\"\n"
                               "#include <opencv2/dnn.hpp>\n");
  t.write("agent/src/model.cpp", "#include <torch/nn.h>\n#include <ATen/ATen.h>\n"
                                 "#include \"justask/features/f.h\"\n");
  t.write("train/src/loop.cpp", "#include <torch/torch.h>\n#include \"justask/agent/model.h\"\n");
  t.write("bench/sim_bench.cpp", "#include \"justask/train/loop.h\"\n#include \"justask/bench/b.h\"\n");
  t.write("app/main.cpp", "#include \"justask/bench/sim_bench.h\"\n#include \"justask/train/loop.h\"\n"
                          "#include \"commands.h\"\n");
  t.write("python/src/m.cpp", "#include \"justask/features/f.h\"\n#include \"justask/navgraph/g.h\"\n"
                              "#include <pybind11/pybind11.h>\n");
  // Not a module folder and not a source file: never scanned.
  t.write("tests/app/cli_test.cpp", "#include \"justask/app/x.h\"\n#include <torch/torch.h>\n");
  t.write("core/README.md", "#include \"justask/app/x.h\"\n");
}

}  // namespace

TEST(Layering, CleanFakeTreeReportsNothing) {
  FakeTree t;
  writeCleanTree(t);
  const auto findings = findUpwardIncludes(t.root());
  EXPECT_TRUE(findings.empty()) << joinLines(findings);
  EXPECT_GE(moduleSourceFiles(t.root()).size(), 10u);
}

TEST(Layering, FakeTreeWithViolationsIsReported) {
  FakeTree t;
  writeCleanTree(t);
  t.write("navgraph/src/x.cpp",
          "// A navgraph file that breaks the rules.\n"
          "#include \"justask/navgraph/g.h\"\n"
          "#include \"justask/agent/y.h\"\n"
          "#include <torch/torch.h>\n");
  t.write("core/include/justask/core/bad.h", "#pragma once\n  #  include <justask/scene/s.h>\n");
  t.write("bench/b.cpp", "#include \"justask/app/commands.h\"\n");
  t.write("scene/src/draw.cpp", "#include \"GL/gl.h\"\n#include <embree3/rtcore.h>\n");
  t.write("navgraph/src/rays.cpp", "#include <embree3/rtcore.h>\n");
  t.write("features/src/t.cc", "#include <ATen/Tensor.h>\n");
  t.write("python/src/p.cpp", "#include \"justask/app/commands.h\"\n");
  t.write("app/py.cpp", "#include \"justask/python/m.h\"\n");
  const auto findings = findUpwardIncludes(t.root());
  const std::string all = joinLines(findings);
  EXPECT_EQ(findings.size(), 9u) << all;
  EXPECT_TRUE(contains(findings, "python/src/p.cpp:1: includes justask/app (python does not depend on app)")) << all;
  EXPECT_TRUE(contains(findings, "app/py.cpp:1: includes justask/python (layer above app)")) << all;
  EXPECT_TRUE(contains(findings, "navgraph/src/x.cpp:3: includes justask/agent (layer above navgraph)")) << all;
  EXPECT_TRUE(contains(findings, "navgraph/src/x.cpp:4: includes <torch/torch.h>")) << all;
  EXPECT_TRUE(contains(findings, "core/include/justask/core/bad.h:2: includes justask/scene (layer above core)"))
      << all;
  EXPECT_TRUE(contains(findings, "bench/b.cpp:1: includes justask/app (layer above bench)")) << all;
  EXPECT_TRUE(contains(findings, "scene/src/draw.cpp:1: includes \"GL/gl.h\"")) << all;
  EXPECT_FALSE(contains(findings, "scene/src/draw.cpp:2: includes <embree3/rtcore.h>")) << all;
  EXPECT_TRUE(contains(findings, "navgraph/src/rays.cpp:1: includes <embree3/rtcore.h>")) << all;
  EXPECT_TRUE(contains(findings, "features/src/t.cc:1: includes <ATen/Tensor.h>")) << all;
  // The allowed includes of the same files are not reported.
  EXPECT_FALSE(contains(findings, "navgraph/src/x.cpp:2")) << all;
}

TEST(Layering, NavgraphIncludingRendererIsUpward) {
  FakeTree t;
  t.write("navgraph/src/v.cpp", "#include \"justask/renderer/panorama.h\"\n");
  t.write("navgraph/src/w.cpp", "#include \"justask/tasks/r2r_tasks.h\"\n");
  t.write("tasks/src/m.cpp", "#include \"justask/navgraph/nav_graph.h\"\n");
  const auto findings = findUpwardIncludes(t.root());
  ASSERT_EQ(findings.size(), 2u) << joinLines(findings);
  EXPECT_EQ(findings[0], "navgraph/src/v.cpp:1: includes justask/renderer (layer above navgraph)");
  EXPECT_EQ(findings[1], "navgraph/src/w.cpp:1: includes justask/tasks (layer above navgraph)");
}

// The renderer stands on the scene alone: graphs and tasks are not its business, although
// both modules sit below it.
TEST(Layering, RendererIncludingNavgraphOrTasksIsReported) {
  FakeTree t;
  t.write("renderer/src/p.cpp", "#include \"justask/navgraph/nav_graph.h\"\n#include \"justask/scene/scene.h\"\n");
  t.write("renderer/include/justask/renderer/q.h", "#pragma once\n#include \"justask/tasks/r2r_tasks.h\"\n");
  const auto findings = findUpwardIncludes(t.root());
  ASSERT_EQ(findings.size(), 2u) << joinLines(findings);
  EXPECT_EQ(findings[0], "renderer/include/justask/renderer/q.h:2: includes justask/tasks (renderer does not depend on tasks)");
  EXPECT_EQ(findings[1], "renderer/src/p.cpp:1: includes justask/navgraph (renderer does not depend on navgraph)");
}

TEST(Layering, RealTreeHasNoUpwardIncludes) {
  const std::string root = JUSTASK_SOURCE_DIR;
  // The checker must actually see the project's sources, or the test proves nothing.
  ASSERT_GE(moduleSourceFiles(root).size(), 20u) << "no sources found under " << root;
  const auto findings = findUpwardIncludes(root);
  EXPECT_TRUE(findings.empty()) << findings.size() << " layering violation(s) under " << root << ":\n"
                                << joinLines(findings);
}

TEST(Layering, LongFunctionsAreFoundInAppOnly) {
  FakeTree t;
  std::string body;
  for (int i = 0; i < 41; ++i) body += "  x += " + std::to_string(i) + ";\n";
  // 43 lines from the opening to the closing brace; braces in strings and comments ignored.
  t.write("app/long.cpp", "namespace justask::app {\nstruct A {\n  int f(int x) const {\n" + body +
                              "  }\n};\nvoid g() {\n  auto s = \"{{{\";  // }}}\n  /* { */\n}\n}\n");
  t.write("app/short.cpp", "void h(CLI::App& app) {\n  app.callback([] {\n    run();\n  });\n}\n"
                               "static const int k[] = {\n" + body + "};\n");
  t.write("train/src/long.cpp", "void g() {\n" + body + "}\n");
  const auto findings = longAppFunctions(t.root(), 40);
  ASSERT_EQ(findings.size(), 1u) << joinLines(findings);
  EXPECT_EQ(findings[0], "app/long.cpp:3: function of 43 lines");
  EXPECT_TRUE(longAppFunctions(t.root(), 43).empty());
}

TEST(Layering, AppHoldsOnlyFlagParsingAndCalls) {
  const std::string root = JUSTASK_SOURCE_DIR;
  const auto findings = longAppFunctions(root, 40);
  EXPECT_TRUE(findings.empty()) << "app/ parses flags and calls one library function per command; move the work "
                                   "into a library (with its tests):\n"
                                << joinLines(findings);
}
