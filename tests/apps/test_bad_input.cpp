// The `hrad` binary on bad input: exit status 2, a message on stderr that names the file, the
// line and the problem, and no output file left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/scene/bad_input_cases.h"

namespace hrad {
namespace {

using testing::TempDir;

struct HradRun {
  int status = -1;
  std::string err;
};

// Runs `hrad ARGS` with stderr captured; stdout is discarded.
HradRun run_hrad(TempDir& dir, const std::string& args) {
  const std::string err_path = dir.file("stderr.txt");
  const std::string cmd =
      std::string("'") + HRAD_BINARY + "' " + args + " >/dev/null 2>'" + err_path + "'";
  const int raw = std::system(cmd.c_str());
  HradRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_path);
  std::ostringstream s;
  s << in.rdbuf();
  r.err = s.str();
  return r;
}

bool exists(const std::string& path) { return std::ifstream(path).good(); }

// Both subcommands that read a scene, with the cheapest settings.
std::vector<std::string> commands(const std::string& scene, const std::string& out) {
  return {"solve '" + scene + "' --method flat --flat-subdiv 1 --json '" + out + "'",
          "formfactors '" + scene + "' --json '" + out + "'"};
}

TEST(BadInput, EveryCaseExitsWithStatusTwoAndNamesFileLineProblem) {
  for (const auto& c : testing::bad_inputs()) {
    TempDir dir;
    dir.write("test.mtl", c.mtl);
    const std::string obj = dir.write("test.obj", c.obj);
    const std::string out = dir.file("out.json");
    for (const auto& args : commands(obj, out)) {
      const HradRun r = run_hrad(dir, args);
      EXPECT_EQ(r.status, 2) << c.name << ": hrad " << args << "\n" << r.err;
      const std::string where = dir.path() + "/" + c.file + ":" + std::to_string(c.line) + ":";
      EXPECT_NE(r.err.find(where), std::string::npos) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find(c.problem), std::string::npos) << c.name << ": " << r.err;
      EXPECT_FALSE(exists(out)) << c.name << ": hrad " << args << " left " << out;
    }
  }
}

TEST(BadInput, MissingSceneFile) {
  TempDir dir;
  const std::string missing = dir.path() + "/missing.obj";
  const std::string out = dir.file("out.json");
  for (const auto& args : commands(missing, out)) {
    const HradRun r = run_hrad(dir, args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No such file"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(out));
  }
}

TEST(BadInput, SolveNeedsAnEmitter) {
  TempDir dir;
  dir.write("test.mtl", testing::kGoodMtl);
  const std::string obj = dir.write("test.obj", std::string(testing::kHead) + "f 1 2 3 4\n");
  const std::string out = dir.file("out.json");
  const HradRun r = run_hrad(dir, commands(obj, out)[0]);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(obj), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("emit"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(out));
}

// hrad reference checks the scene as hrad solve does (check_solvable, in the library's entry
// point make_reference): no emitter is an input error for both kinds, nothing written.
TEST(BadInput, ReferenceNeedsAnEmitter) {
  TempDir dir;
  dir.write("test.mtl", testing::kGoodMtl);
  const std::string obj = dir.write("test.obj", std::string(testing::kHead) + "f 1 2 3 4\n");
  const std::string out = dir.file("out.json");
  for (const char* kind : {"flat", "montecarlo"}) {
    const HradRun r = run_hrad(dir, std::string("reference '") + obj + "' --kind " + kind +
                                        " --points 16 --out '" + out + "'");
    EXPECT_EQ(r.status, 2) << kind << ": " << r.err;
    EXPECT_NE(r.err.find(obj), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("emit"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(out)) << kind;
  }
}

// Its options are the library's reference table: a value out of range, of the wrong type or for
// the other kind is refused by the library's message, naming the flag.
TEST(BadInput, ReferenceOptionsAreCheckedByTheLibrary) {
  TempDir dir;
  const std::string out = dir.file("out.json");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--kind flat --samples 8", "--samples: applies to the montecarlo kind only, not to flat"},
      {"--kind montecarlo --flat-subdiv 0", "--flat-subdiv: 0 is out of range [1, 256]"},
      {"--kind exact", "--kind: 'exact' is not one of flat, montecarlo"},
      {"--kind flat --points abc", "--points: 'abc' is not an integer"},
      {"--kind flat --ff-tol 2", "--ff-tol: 2 is out of range [1e-14, 1]"},
  };
  for (const auto& [args, message] : cases) {
    const HradRun r = run_hrad(dir, "reference cornell " + args + " --out '" + out + "'");
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("hrad: error: " + message), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(exists(out)) << args;
  }
}

}  // namespace
}  // namespace hrad
