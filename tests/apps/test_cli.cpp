// The `hrad` command as a user runs it: JSON layout, help, determinism across threads.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct CmdResult {
  int status = -1;
  std::string out;
};

// Runs hrad with arguments (shell syntax), capturing stdout and stderr together.
CmdResult hrad(const std::string& args) {
  const std::string cmd = std::string(HRAD_BINARY) + " " + args + " 2>&1";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int w = pclose(p);
  r.status = WIFEXITED(w) ? WEXITSTATUS(w) : -1;
  return r;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

// Files in a folder of this test process's own: ctest runs the tests in parallel processes.
std::string temp(const std::string& name) {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/hrad_cli_" + std::to_string(getpid());
    mkdir(d.c_str(), 0700);
    return d;
  }();
  return dir + "/" + name;
}

TEST(Cli, HelpOnEverySubcommand) {
  for (const std::string sub : {"", "solve", "formfactors"}) {
    const CmdResult r = hrad(sub + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << r.out;
  }
  EXPECT_EQ(hrad("").status, 2) << "a subcommand is required";
  EXPECT_EQ(hrad("solve cornell --no-such-flag").status, 2);
  EXPECT_EQ(hrad("solve cornell --method flat --solver gather-gs").status, 2);
}

TEST(Cli, FlatSolveJsonLayout) {
  const std::string out = temp("flat.json");
  const CmdResult r = hrad("solve cornell --method flat --flat-subdiv 2 --solver gauss-seidel --json " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = read_json(out);
  ASSERT_EQ(j["patches"].size(), 20u);
  for (const auto& p : j["patches"]) {
    for (const char* key : {"index", "material", "area", "reflectance", "emission", "radiosity"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
  }
  EXPECT_EQ(j["patches"][0]["material"], "light");
  // E = pi Ke for the light (Ke 17 12 4).
  EXPECT_NEAR(j["patches"][0]["emission"][0].get<double>(), 17 * 3.14159265358979, 1e-9);
  for (const char* key : {"elements", "form_factors", "rays", "iterations", "residual", "seconds",
                          "peak_memory_bytes"}) {
    EXPECT_TRUE(j["stats"].contains(key)) << key;
  }
  for (int c = 0; c < 3; ++c) {
    const double e = j["power"]["emitted"][c], a = j["power"]["absorbed"][c],
                 x = j["power"]["escaped"][c];
    EXPECT_NEAR(a + x, e, 1e-6 * e);
  }
}

// --reference: a hierarchical solve's error is that of its final gather at the reference's
// points, with the leaves' constants beside it ("leaves"), both on the summary line; at
// --gather-rays 0, and for a flat solve, the error is the leaves' alone.
TEST(Cli, ReferenceErrorIsTheFinalGatherWithTheLeavesBeside) {
  const std::string ref = temp("cornell_ref.json"), out = temp("gathered.json"),
                    off = temp("leaves.json"), flat = temp("flat_ref.json");
  ASSERT_EQ(hrad("reference cornell --kind flat --flat-subdiv 4 --points 256 --out " + ref).status,
            0);
  const CmdResult r = hrad("solve cornell --reference " + ref + " --json " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("by the final gather (the leaves' constants: "), std::string::npos) << r.out;
  const auto j = read_json(out);
  ASSERT_TRUE(j["error"].contains("leaves"));
  EXPECT_EQ(j["error"]["leaves"]["faces"].size(), j["error"]["faces"].size());
  EXPECT_EQ(j["stats"]["final_gather"]["points"], j["error"]["points"]);
  EXPECT_GT(j["stats"]["final_gather"]["rays"].get<double>(), 0);
  EXPECT_GT(j["stats"]["seconds"]["final_gather"].get<double>(), 0);
  ASSERT_EQ(hrad("solve cornell --gather-rays 0 --reference " + ref + " --json " + off).status, 0);
  const auto k = read_json(off);
  EXPECT_FALSE(k["error"].contains("leaves"));
  EXPECT_FALSE(k["stats"].contains("final_gather"));
  EXPECT_EQ(k["error"]["L1"], j["error"]["leaves"]["L1"]);
  EXPECT_NE(k["error"]["L1"], j["error"]["L1"]);
  ASSERT_EQ(
      hrad("solve cornell --method flat --flat-subdiv 2 --reference " + ref + " --json " + flat)
          .status,
      0);
  EXPECT_FALSE(read_json(flat)["error"].contains("leaves"));
}

TEST(Cli, FormFactorsOfTheFurnaceRowsSumToOne) {
  const std::string out = temp("ff.json");
  const CmdResult r = hrad("formfactors furnace --json " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = read_json(out);
  ASSERT_EQ(j["F"].size(), 6u);
  ASSERT_EQ(j["areas"].size(), 6u);
  for (const auto& row : j["F"]) {
    double sum = 0;
    for (double f : row) sum += f;
    EXPECT_NEAR(sum, 1.0, 1e-6);
  }
  EXPECT_EQ(j["partly_occluded"].size(), 0u) << "nothing occludes inside a convex box";
  // Each face of the unit cube sees one opposite face (Howell C-11, X = Y = 1) and four
  // adjacent ones (C-14, W = H = 1), values from tests/data/form_factors.json; the command's
  // 1e-6 relative tolerance bounds each entry.
  const double opposite = 0.19982489569838738, adjacent = 0.20004377607540316;
  for (size_t i = 0; i < 6; ++i) {
    int n_opposite = 0, n_adjacent = 0;
    for (size_t k = 0; k < 6; ++k) {
      const double f = j["F"][i][k];
      if (k == i) {
        EXPECT_EQ(f, 0.0);
      } else if (std::abs(f - opposite) < 1e-6 * opposite) {
        ++n_opposite;
      } else if (std::abs(f - adjacent) < 1e-6 * adjacent) {
        ++n_adjacent;
      } else {
        ADD_FAILURE() << "F[" << i << "][" << k << "] = " << f << " is neither C-11 nor C-14";
      }
    }
    EXPECT_EQ(n_opposite, 1) << "face " << i;
    EXPECT_EQ(n_adjacent, 4) << "face " << i;
  }
}

TEST(Cli, FormFactorsReportPartialOcclusion) {
  const std::string out = temp("ff_cornell.json");
  const CmdResult r = hrad("formfactors cornell --json " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = read_json(out);
  EXPECT_GT(j["partly_occluded"].size(), 0u);
  for (const auto& p : j["partly_occluded"]) {
    EXPECT_GT(p["visible_fraction"].get<double>(), 0);
    EXPECT_LT(p["visible_fraction"].get<double>(), 1);
  }
}

// A budget stops refinement, not the run: a warning, and the JSON names the budget. At 3,000
// links the Cornell Box's answer loses 29% of its light (unresolved coarse links): written, but
// untrusted (exit status 3).
// A link budget too small for the cluster links at the default separation: the hierarchy is
// built again closer (3 left 821 unresolved, 2 left 126, 1.33 none), and the answer, coarser,
// keeps its light (2.5% lost; with the unresolved links kept it lost more than 5%: exit 3).
TEST(Cli, BudgetStopsRefinementWithAWarning) {
  const std::string out = temp("budget.json");
  const CmdResult r = hrad("solve cornell --max-links 3000 --json " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: budget max_links reached"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("built again at cluster separation"), std::string::npos) << r.out;
  const auto j = read_json(out);
  EXPECT_EQ(j["stats"]["refinement_stopped_by"], "max_links");
  EXPECT_LE(j["stats"]["links"].get<long>(), 3000);
  EXPECT_EQ(j["stats"]["unresolved_cluster_links"].get<long>(), 0);
  EXPECT_LT(j["hierarchical"]["cluster_separation"].get<double>(), 3.0);
  EXPECT_TRUE(j["stats"]["converged"].get<bool>()) << "the solve still finishes on what was built";
  EXPECT_TRUE(j["trusted"].get<bool>());
}

// An answer that cannot be trusted is written but is no success: a memory budget far too small
// for the closed hall leaves cluster links that carry nothing, the answer loses more than 5% of
// its light, and hrad exits with status 3, its JSON saying why and its last line too.
TEST(Cli, UntrustedAnswerExitsWithStatusThree) {
  const std::string out = temp("untrusted.json");
  const CmdResult r =
      hrad("solve " + std::string(HRAD_SOURCE_DIR) + "/scenes/hall.obj --max-memory 1048576 --json " + out);
  ASSERT_EQ(r.status, 3) << r.out;
  std::string last = r.out.substr(0, r.out.size() - 1);
  last = last.substr(last.rfind('\n') + 1);
  EXPECT_EQ(last.rfind("hrad: untrusted answer (exit status 3): the answer loses", 0), 0u) << last;
  const auto j = read_json(out);
  EXPECT_FALSE(j["trusted"].get<bool>());
  ASSERT_GE(j["untrusted_reasons"].size(), 1u);
  // The same scene at the defaults is trusted, exit 0.
  const CmdResult ok = hrad("solve " + std::string(HRAD_SOURCE_DIR) + "/scenes/hall.obj --json " + out);
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_TRUE(read_json(out)["trusted"].get<bool>());
  EXPECT_TRUE(read_json(out)["untrusted_reasons"].empty());
}

// Same input and seed, same answer with any number of threads (costs aside).
// --view-gather vertices (render/view_gather.h): a hierarchical solve gathers the smooth
// reconstruction's vertices and reports each face's radiosity_gathered beside its radiosity,
// which stays the leaves' average; without it (solve's default) the JSON is as it was; what
// the solve cannot give is refused (exit status 2).
TEST(Cli, ViewGatherAddsGatheredFacesBesideTheLeaves) {
  const std::string on = temp("view_on.json"), off = temp("view_off.json"),
                    flat = temp("view_flat.json");
  const CmdResult r = hrad("solve cornell --view-gather vertices --json " + on);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("hrad: view gather at "), std::string::npos) << r.out;
  ASSERT_EQ(hrad("solve cornell --json " + off).status, 0);
  const auto j = read_json(on), k = read_json(off);
  ASSERT_TRUE(j["stats"].contains("view_gather"));
  const auto& v = j["stats"]["view_gather"];
  EXPECT_EQ(v["mode"], "vertices");
  EXPECT_GT(v["vertices"]["points"].get<double>(), 0);
  EXPECT_GT(v["vertices"]["rays"].get<double>(), 0);
  EXPECT_EQ(v["points"], v["vertices"]["points"]);
  EXPECT_GT(j["stats"]["seconds"]["view_gather"].get<double>(), 0);
  EXPECT_FALSE(k["stats"].contains("view_gather"));
  ASSERT_EQ(j["patches"].size(), k["patches"].size());
  double largest = 0;
  for (size_t f = 0; f < j["patches"].size(); ++f) {
    EXPECT_EQ(j["patches"][f]["radiosity"], k["patches"][f]["radiosity"]) << f;
    EXPECT_FALSE(k["patches"][f].contains("radiosity_gathered"));
    ASSERT_TRUE(j["patches"][f].contains("radiosity_gathered"));
    for (int c = 0; c < 3; ++c) {
      const double a = j["patches"][f]["radiosity"][c], b = j["patches"][f]["radiosity_gathered"][c];
      largest = std::max(largest, std::abs(a - b) / std::max(a, 1e-12));
    }
  }
  // Close to the leaves' average (the same light), and not it (the gather's own values).
  EXPECT_GT(largest, 1e-4);
  EXPECT_LT(largest, 0.1);
  ASSERT_EQ(hrad("solve cornell --view-gather none --json " + off).status, 0);
  EXPECT_EQ(read_json(off)["patches"], k["patches"]);
  // The flat method has no gather: its default is none, an explicit choice is refused.
  ASSERT_EQ(hrad("solve cornell --method flat --flat-subdiv 2 --json " + flat).status, 0);
  EXPECT_FALSE(read_json(flat)["patches"][0].contains("radiosity_gathered"));
  for (const std::string bad :
       {"--method flat --flat-subdiv 2 --view-gather vertices", "--view-gather pixels",
        "--gather-rays 0 --view-gather vertices", "--view-gather everywhere"}) {
    const CmdResult e = hrad("solve cornell " + bad + " --json " + temp("refused.json"));
    EXPECT_EQ(e.status, 2) << bad << ": " << e.out;
    EXPECT_NE(e.out.find("--view-gather"), std::string::npos) << bad << ": " << e.out;
  }
  EXPECT_EQ(hrad("solve cornell --method flat --flat-subdiv 2 --view-gather none --json " + flat)
                .status,
            0);
}

TEST(Cli, ThreadCountDoesNotChangeTheAnswer) {
  for (const std::string method : {"flat --flat-subdiv 3", "hierarchical --view-gather vertices"}) {
    nlohmann::json results[2];
    for (int t = 1; t <= 2; ++t) {
      const std::string out = temp("threads" + std::to_string(t) + ".json");
      const CmdResult r = hrad("solve cornell --method " + method + " --threads " + std::to_string(t) +
                         " --seed 7 --json " + out);
      ASSERT_EQ(r.status, 0) << r.out;
      results[t - 1] = read_json(out);
    }
    EXPECT_EQ(results[0]["patches"], results[1]["patches"]) << method;
    EXPECT_EQ(results[0]["power"], results[1]["power"]) << method;
    EXPECT_EQ(results[0]["stats"]["rays"], results[1]["stats"]["rays"]) << method;
  }
}

// The options table (solvers/options.h) as the command line sees it: docs/cli.md's table is the
// generated one, and every option is refused with a wrong method, out of range and of the
// wrong type, by an error naming it (exit status 2).
TEST(Options, CliDocTableIsTheGeneratedOne) {
  std::ifstream f(std::string(HRAD_SOURCE_DIR) + "/docs/cli.md");
  std::stringstream doc;
  doc << f.rdbuf();
  const std::string text = doc.str();
  const std::string begin = "checks it -->\n", end = "<!-- end of the options table -->";
  const size_t a = text.find(begin), b = text.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  const CmdResult r = hrad("options --markdown");
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(text.substr(a + begin.size(), b - a - begin.size()), r.out)
      << "docs/cli.md's options table differs from `hrad options --markdown`: regenerate it";
}

// One refused command line: exit status 2, an error naming the flag, no solve.
void expect_refused(const std::string& args, const std::string& flag) {
  const CmdResult r = hrad("solve cornell " + args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
  EXPECT_NE(r.out.find("hrad: error: " + flag + ":"), std::string::npos) << args << "\n" << r.out;
}

TEST(Options, EveryOptionRefusedWithWrongMethodRangeAndType) {
  const CmdResult table = hrad("options");
  ASSERT_EQ(table.status, 0);
  const nlohmann::json rows = nlohmann::json::parse(table.out);
  ASSERT_GT(rows.size(), 20u);
  int cases = 0;
  for (const auto& row : rows) {
    const std::string name = row["name"], type = row["type"], flag = "--" + name;
    // A value of the right type and range, to isolate the method check.
    std::string good = type == "integer" ? "1" : type == "real" ? "0.5" : "x";
    if (row.contains("min") && type == "integer") good = std::to_string(row["min"].get<long long>() + 1);
    if (row.contains("choices")) good = row["choices"][0];
    const std::string with_value = type == "flag" ? flag : flag + " " + good;
    if (row["methods"].size() == 1) {
      const std::string other = row["methods"][0] == "flat" ? "hierarchical" : "flat";
      expect_refused("--method " + other + " " + with_value, flag);
      ++cases;
    }
    if (row.contains("min")) {
      const double lo = row["min"];
      std::ostringstream below;
      below.precision(17);
      below << (type == "integer" ? lo - 1 : (lo > 0 ? lo / 2 : -1.0));
      expect_refused(flag + " " + below.str(), flag);
      ++cases;
      if (!row["max"].is_null()) {
        std::ostringstream above;
        above.precision(17);
        above << (type == "integer" ? row["max"].get<double>() + 1 : row["max"].get<double>() * 2);
        // Integers up to 9e18 have no larger representable value on the way: skip them.
        if (row["max"].get<double>() < 1e15) {
          expect_refused(flag + " " + above.str(), flag);
          ++cases;
        }
      }
    }
    if (row.contains("choices")) {
      expect_refused(flag + " no-such-value", flag);
      ++cases;
    }
    if (type == "integer" || type == "real") {
      expect_refused(flag + " abc", flag);
      ++cases;
    }
    if (type == "integer") {
      expect_refused(flag + " 1.5", flag);
      ++cases;
    }
    if (type == "flag") {
      expect_refused(flag + "=abc", flag);
      ++cases;
    }
  }
  EXPECT_GT(cases, 50);
}

}  // namespace

namespace {

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// A 2 x 2 grey square (rd 0.5) and a unit lamp (ed 183.07: E = 1 in every channel), one-sided,
// and a sphere of radius 1 at 8 segments: info's sums against hand-counted ones.
const char* kInfoScene =
    "m grey =\n\tc\n\trd 0.5\n\tsides 1\n"
    "m lamp =\n\tc\n\ted 183.07\n\tsides 1\n"
    "v a =\n\tp 0 0 0\nv b =\n\tp 2 0 0\nv c =\n\tp 2 2 0\nv d =\n\tp 0 2 0\n"
    "v e =\n\tp 0 0 1\nv f =\n\tp 1 0 1\nv g =\n\tp 1 1 1\nv h =\n\tp 0 1 1\n"
    "v s =\n\tp 5 5 5\n"
    "o things\nm grey\nf a b c d\nm lamp\nf e h g f\no\nm grey\nsides 2\nsph s 1\n";

// ../shared/reproducers/near_planar_crash.obj (copied to tests/data/reproducers): three faces
// of a real office, two edge-sharing quads 1e-8 off planar whose vertices' signed distances
// alternate in sign, and a lamp. It crashed the point-to-polygon kernel (a write past its
// clipping array) with SIGSEGV. Every solver of both methods must now finish with exit status
// 0 and a converged, finite, non-negative answer.
TEST(Cli, NearPlanarCrashReproducerSolvesWithEverySolver) {
  const std::string scene = std::string(HRAD_TEST_DATA) + "/reproducers/near_planar_crash.obj";
  const std::vector<std::pair<std::string, std::vector<std::string>>> methods = {
      {"hierarchical", {"gather-jacobi", "gather-gs", "shoot"}},
      {"flat", {"jacobi", "gauss-seidel", "southwell", "direct"}}};
  for (const auto& [method, solvers] : methods) {
    for (const std::string& solver : solvers) {
      SCOPED_TRACE(method + " " + solver);
      const std::string out = temp("reproducer_" + solver + ".json");
      const CmdResult r =
          hrad("solve " + scene + " --method " + method + " --solver " + solver + " --json " + out);
      ASSERT_EQ(r.status, 0) << r.out;
      const auto j = read_json(out);
      EXPECT_TRUE(j["stats"]["converged"].get<bool>());
      ASSERT_EQ(j["patches"].size(), 3u);
      for (const auto& p : j["patches"]) {
        for (const auto& c : p["radiosity"]) {
          EXPECT_TRUE(std::isfinite(c.get<double>()));
          EXPECT_GE(c.get<double>(), 0.0);
        }
      }
      // The lamp emits pi Ke and reflects nothing (Kd 0).
      EXPECT_NEAR(j["patches"][0]["radiosity"][0].get<double>(), 3.14159265358979 * 3.2579965,
                  1e-9);
    }
  }
}

}  // namespace

TEST(Cli, InfoCountsWhatTheImporterMade) {
  const std::string scene = temp("info.mgf");
  write_file(scene, kInfoScene);
  const std::string out = temp("info.json");
  // What the importer made: without conditioning (which finds no contact here anyway).
  const CmdResult r = hrad("info " + scene + " --tessellation 8 --no-conform --json " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = read_json(out);
  EXPECT_TRUE(j["conform"].is_null());
  // The sphere: 8 x 4 facets, two-sided.
  EXPECT_EQ(j["input_faces"], 2 + 32);
  EXPECT_EQ(j["faces"], 2 + 64);
  EXPECT_EQ(j["two_sided_faces"], 32);
  EXPECT_EQ(j["triangles"], 2 * 16);  // the sphere's polar caps
  EXPECT_EQ(j["groups"], 1);
  // Sphere area at 8 segments: N * sum over 4 bands of (p0 + p1) sin(pi/8) * slant.
  double sphere = 0;
  const double pi = 3.14159265358979323846;
  for (int k = 0; k < 4; ++k) {
    const double t0 = pi * k / 4, t1 = pi * (k + 1) / 4;
    const double p0 = std::sin(t0), p1 = std::sin(t1), dz = std::cos(t0) - std::cos(t1);
    sphere += 8 * (p0 + p1) * std::sin(pi / 8) * std::sqrt(dz * dz + std::pow((p0 - p1) * std::cos(pi / 8), 2));
  }
  EXPECT_NEAR(j["area"].get<double>(), 4 + 1 + 2 * sphere, 1e-12);
  EXPECT_NEAR(j["surface_area"].get<double>(), 4 + 1 + sphere, 1e-12);
  EXPECT_NEAR(j["emitting_area"].get<double>(), 1, 1e-15);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(j["emitted_power"][c].get<double>(), 1, 1e-12);
    EXPECT_NEAR(j["reflectance_area"][c].get<double>(), 0.5 * (4 + 2 * sphere), 1e-12);
  }
  // The table names the same counts.
  const CmdResult t = hrad("info " + scene + " --tessellation 8");
  EXPECT_EQ(t.status, 0);
  EXPECT_NE(t.out.find("66 (34 input faces, 32 of them two-sided)"), std::string::npos) << t.out;
  // Conditioned (the default): the floating two-sided sphere keeps both sides, though its
  // outside sees the rest of the scene only through a small solid angle.
  ASSERT_EQ(hrad("info " + scene + " --tessellation 8 --json " + out).status, 0);
  const auto c = read_json(out);
  ASSERT_FALSE(c["conform"].is_null());
  EXPECT_EQ(c["conform"]["pieces_dropped"], 0);
  EXPECT_EQ(c["faces"], j["faces"]);
  EXPECT_EQ(c["patches"], j["patches"]);
}

// What the MGF import skipped and repaired is counted in `hrad info --json` and listed in its
// table: an unknown entity (skipped), a material whose rd + rs reaches 1 (scaled below it).
TEST(Cli, InfoCountsMgfRepairs) {
  const std::string scene = temp("repairs.mgf");
  write_file(scene,
             "# a note\n/usr/people/office/table.rad\nm shiny =\n\tc\n\trd 0.7\n\trs 0.4 0\n"
             "\tsides 1\nv a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nf a b c\n"
             "lamp 3\n");
  const std::string out = temp("repairs.json");
  ASSERT_EQ(hrad("info " + scene + " --json " + out).status, 0);
  const auto j = read_json(out);
  EXPECT_EQ(j["unknown_entities"], 2);
  ASSERT_EQ(j["unknown"].size(), 2u);
  EXPECT_EQ(j["unknown"][0]["entity"], "/usr/people/office/table.rad");
  EXPECT_EQ(j["unknown"][0]["line"], 2);
  EXPECT_EQ(j["unknown"][1]["entity"], "lamp");
  EXPECT_EQ(j["unknown"][1]["line"], 15);
  EXPECT_EQ(j["materials_scaled"], 1);
  EXPECT_EQ(j["colours_clipped"], 0);
  const CmdResult table = hrad("info " + scene);
  EXPECT_EQ(table.status, 0);
  EXPECT_EQ(j["faces_skipped"], 0);
  EXPECT_NE(table.out.find("2 unknown entities skipped, 0 colours clipped, 1 materials scaled"),
            std::string::npos)
      << table.out;
  EXPECT_NE(table.out.find("unknown 'lamp'"), std::string::npos) << table.out;
}

TEST(Cli, MgfErrorsExitWithStatusTwo) {
  const std::string inc = temp("bad_inc.mgf");
  write_file(inc, "v a =\n\tp 0 0 0\nf a a2 a3\n");
  const std::string scene = temp("bad_main.mgf");
  write_file(scene, "m g =\n\trd 0.5\ni bad_inc.mgf -t 1 0 0\n");
  for (const std::string cmd : {"info", "solve", "formfactors"}) {
    const CmdResult r = hrad(cmd + " " + scene);
    EXPECT_EQ(r.status, 2) << cmd << r.out;
    EXPECT_NE(r.out.find("bad_inc.mgf:3: unknown vertex 'a2'"), std::string::npos) << r.out;
  }
  EXPECT_EQ(hrad("info " + scene + " --tessellation 2").status, 2);
  EXPECT_EQ(hrad("info cornell --two-sided").status, 2);
}

// The solve JSON reports a two-sided surface per face and side.
TEST(Cli, SolveJsonReportsSides) {
  const std::string scene = temp("sides.mgf");
  write_file(scene, kInfoScene);
  const std::string out = temp("sides.json");
  const CmdResult r = hrad("solve " + scene + " --tessellation 8 --method flat --flat-subdiv 1 --json " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = read_json(out);
  ASSERT_EQ(j["patches"].size(), 66u);
  EXPECT_EQ(j["patches"][0]["side"], "front");
  EXPECT_EQ(j["patches"][2]["side"], "front");
  EXPECT_EQ(j["patches"][3]["side"], "back");
  EXPECT_EQ(j["patches"][3]["input_face"], j["patches"][2]["input_face"]);
  EXPECT_EQ(j["patches"][3]["input_face"], 2);
}
