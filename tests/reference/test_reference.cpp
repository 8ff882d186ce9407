// Reference files (round trip, refusal for another scene, malformed input) and error metrics
// (zero against itself, the expected figures for known perturbations).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>

#include "reference/error_metrics.h"
#include "reference/reference.h"
#include "solvers/flat.h"
#include "util/check.h"

namespace hrad {
namespace {

std::string temp_path(const std::string& name) {
  // gtest's TempDir ends with a separator (the system's temporary folder by default).
  return ::testing::TempDir() + "hrad_" + name;
}

// A flat reference of the furnace, cheap: 2 x 2 elements a patch, 16 points a patch.
Reference furnace_reference() {
  ReferenceOptions o;
  o.points.total = 0;
  o.points.min_per_patch = 16;
  o.flat_subdiv = 2;
  return make_flat_reference(load_scene("furnace"), o);
}

TEST(ReferenceFile, RoundTrip) {
  const Reference ref = furnace_reference();
  const Reference back =
      reference_from_json(nlohmann::json::parse(reference_json(ref).dump()), "x.json");
  EXPECT_EQ(back.kind, "flat");
  EXPECT_EQ(back.scene_hash, ref.scene_hash);
  ASSERT_EQ(back.points.size(), ref.points.size());
  for (size_t i = 0; i < ref.points.size(); ++i) {
    EXPECT_EQ(back.points.patch[i], ref.points.patch[i]);
    // nlohmann writes doubles with the shortest representation that reads back exactly.
    EXPECT_EQ(back.points.position[i], ref.points.position[i]);
    EXPECT_EQ(back.points.weight[i], ref.points.weight[i]);
    EXPECT_TRUE((back.B[i] == ref.B[i]).all());
  }
  EXPECT_FALSE(back.has_standard_error());
  EXPECT_NE(ref.evaluation.find("piecewise constant"), std::string::npos);
}

TEST(ReferenceFile, RefusedForAnotherScene) {
  const Reference ref = furnace_reference();
  const std::string path = temp_path("furnace_reference.json");
  { std::ofstream(path) << reference_json(ref).dump(); }
  const Reference read = read_reference_file(path);
  EXPECT_NO_THROW(check_reference_scene(read, load_scene("furnace"), path));
  // The cube has the furnace's geometry but another emission: another content hash.
  for (const char* other : {"cube", "furnace:0.6", "cornell"}) {
    try {
      check_reference_scene(read, load_scene(other), path);
      ADD_FAILURE() << "accepted for " << other;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("content hash"), std::string::npos) << what;
    }
  }
  std::remove(path.c_str());
}

TEST(ReferenceFile, MalformedIsAnInputError) {
  nlohmann::json j = reference_json(furnace_reference());
  EXPECT_THROW(reference_from_json(nlohmann::json::object(), "f.json"), InputError);
  nlohmann::json short_B = j;
  short_B["B"].erase(0);
  EXPECT_THROW(reference_from_json(short_B, "f.json"), InputError);
  nlohmann::json no_se = j;
  no_se["kind"] = "montecarlo";  // a Monte Carlo reference must carry standard errors
  EXPECT_THROW(reference_from_json(no_se, "f.json"), InputError);
  nlohmann::json bad_weight = j;
  bad_weight["points"]["weight"][3] = -1.0;
  EXPECT_THROW(reference_from_json(bad_weight, "f.json"), InputError);
  const std::string path = temp_path("not_json.json");
  { std::ofstream(path) << "{ this is not json"; }
  EXPECT_THROW(read_reference_file(path), InputError);
  std::remove(path.c_str());
  EXPECT_THROW(read_reference_file(temp_path("missing_reference.json")), InputError);
}

// A flat solution of the Cornell Box and a reference made from it at the evaluation points.
class CornellMetrics : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(load_scene("cornell"));
    FlatOptions fo;
    fo.subdiv = 2;
    solution_ = new Solution(solve_flat(*scene_, fo));
    reference_ = new Reference;
    reference_->kind = "flat";
    reference_->scene_hash = scene_->content_hash;
    EvaluationPointOptions po;
    po.total = 1000;
    reference_->points = make_evaluation_points(*scene_, po);
    size_t outside = 1;
    reference_->B = evaluate_at_points(*scene_, solution_->leaves, reference_->points, &outside);
    EXPECT_EQ(outside, 0u);
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete solution_;
    delete reference_;
  }
  static Scene* scene_;
  static Solution* solution_;
  static Reference* reference_;
};
Scene* CornellMetrics::scene_ = nullptr;
Solution* CornellMetrics::solution_ = nullptr;
Reference* CornellMetrics::reference_ = nullptr;

TEST_F(CornellMetrics, ZeroAgainstItself) {
  const ErrorReport r = solution_error(*scene_, *solution_, *reference_);
  EXPECT_EQ(r.points_outside, 0u);
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(r.B.total.L1[c], 0.0);
    EXPECT_EQ(r.B.total.L2[c], 0.0);
    EXPECT_EQ(r.B.total.Linf[c], 0.0);
  }
  ASSERT_EQ(r.B.per_face.size(), scene_->faces.size());
  for (int c = 0; c < 4; ++c) EXPECT_EQ(r.reflected.total.L1[c], 0.0);
  for (const ErrorFigures& f : r.B.per_face) EXPECT_EQ(f.L1[3], 0.0);
}

// B scaled by (1 + delta) everywhere: |B - Bref| = delta |Bref| at every point, so every
// relative figure is delta, up to rounding (1e-12 relative).
TEST_F(CornellMetrics, UniformScaleGivesDelta) {
  const double delta = 0.03;
  Solution scaled = *solution_;
  for (RGB& b : scaled.leaves.B) b *= 1 + delta;
  const ErrorReport r = solution_error(*scene_, scaled, *reference_);
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(r.B.total.L1[c], delta, 1e-12);
    EXPECT_NEAR(r.B.total.L2[c], delta, 1e-12);
    EXPECT_NEAR(r.B.total.Linf[c], delta, 1e-12);
  }
  for (const ErrorFigures& f : r.B.per_face) EXPECT_NEAR(f.L1[1], delta, 1e-12);
}

// An offset of d on one face only: its points' errors are d, everything else 0, so with W_f
// the face's weight and the sums over all points,
//   L1 = d W_f / sum w|Bref|,  L2 = d sqrt(W_f) / sqrt(sum w Bref^2),  Linf = d / max|Bref|,
// and on that face L1 = d W_f / sum_f w|Bref|; other faces 0.
TEST_F(CornellMetrics, OffsetOnOneFaceGivesExpectedFigures) {
  const int face = 0;
  const double d = 1.5;
  Solution shifted = *solution_;
  for (size_t k = 0; k < shifted.leaves.size(); ++k) {
    if (scene_->patches[size_t(shifted.leaves.patch[k])].face == face) shifted.leaves.B[k] += d;
  }
  double W_f = 0, abs_all = 0, sq_all = 0, max_all = 0, abs_f = 0, abs_reflected = 0;
  const Reference& ref = *reference_;
  for (size_t i = 0; i < ref.points.size(); ++i) {
    const double w = ref.points.weight[i], b = ref.B[i][0];
    abs_all += w * std::abs(b);
    abs_reflected += w * std::abs(b - scene_->patches[size_t(ref.points.patch[i])].E[0]);
    sq_all += w * b * b;
    max_all = std::max(max_all, std::abs(b));
    if (scene_->patches[size_t(ref.points.patch[i])].face == face) {
      W_f += w;
      abs_f += w * std::abs(b);
    }
  }
  const ErrorReport r = solution_error(*scene_, shifted, ref);
  EXPECT_NEAR(r.B.total.L1[0], d * W_f / abs_all, 1e-12);
  EXPECT_NEAR(r.B.total.L2[0], d * std::sqrt(W_f) / std::sqrt(sq_all), 1e-12);
  EXPECT_NEAR(r.B.total.Linf[0], d / max_all, 1e-12);
  EXPECT_NEAR(r.B.per_face[size_t(face)].L1[0], d * W_f / abs_f, 1e-12);
  // Face 0 is the lamp: of B - E its points hold little, so the same offset weighs more.
  EXPECT_NEAR(r.reflected.total.L1[0], d * W_f / abs_reflected, 1e-12);
  EXPECT_GT(r.reflected.total.L1[0], 1.5 * r.B.total.L1[0]);
  // Luminance: the offset is d in every channel, so d in luminance (weights sum to 1).
  EXPECT_NEAR(
      r.B.per_face[size_t(face)].Linf[3],
      d /
          [&] {
            double m = 0;
            for (size_t i = 0; i < ref.points.size(); ++i) {
              if (scene_->patches[size_t(ref.points.patch[i])].face == face)
                m = std::max(m, luminance(ref.B[i]));
            }
            return m;
          }(),
      1e-12);
  for (size_t f = 1; f < r.B.per_face.size(); ++f) EXPECT_EQ(r.B.per_face[f].L1[0], 0.0);
}

// Noise figures: a constant standard error s gives noise L1 = sqrt(2/pi) s W / sum w|Bref|.
TEST_F(CornellMetrics, NoiseFiguresOfAConstantStandardError) {
  Reference noisy = *reference_;
  noisy.kind = "montecarlo";
  const double s = 0.25;
  noisy.standard_error.assign(noisy.points.size(), RGB::Constant(s));
  noisy.standard_error_luminance.assign(noisy.points.size(), s);
  double W = 0, abs_all = 0, sq_all = 0;
  for (size_t i = 0; i < noisy.points.size(); ++i) {
    W += noisy.points.weight[i];
    abs_all += noisy.points.weight[i] * std::abs(noisy.B[i][2]);
    sq_all += noisy.points.weight[i] * noisy.B[i][2] * noisy.B[i][2];
  }
  const ErrorReport r = solution_error(*scene_, *solution_, noisy);
  ASSERT_TRUE(r.has_noise);
  EXPECT_NEAR(r.B.noise_total.L1[2], std::sqrt(2 / kPi) * s * W / abs_all, 1e-12);
  EXPECT_NEAR(r.B.noise_total.L2[2], s * std::sqrt(W) / std::sqrt(sq_all), 1e-12);
  const nlohmann::json j = error_json(r, noisy);
  EXPECT_TRUE(j.contains("noise"));
  EXPECT_EQ(j["faces"].size(), scene_->faces.size());
  EXPECT_EQ(j["L1"]["luminance"].get<double>(), 0.0);
}

// `hrad reference`'s options in the library's table (reference_option_table): the struct's
// defaults are the table's, values out of range and options of the other kind are refused, and
// the entry points refuse a scene without emitters instead of reaching the Monte Carlo
// estimator's internal check.
std::string reference_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ReferenceOptionsTable, DefaultsAreTheStructs) {
  const ReferenceOptions defaults;
  int rows = 0;
  for (const auto& r : reference_option_table().rows()) {
    ASSERT_TRUE(r.default_value.has_value()) << r.name;
    EXPECT_EQ(r.get(defaults), *r.default_value) << r.name;
    ++rows;
  }
  EXPECT_EQ(rows, 9);
  EXPECT_EQ(reference_option_table().find("flat_subdiv")->max, kMaxFlatSubdiv);
  EXPECT_EQ(reference_option_table().find("samples")->default_text, "256");
}

TEST(ReferenceOptionsTable, RefusesRangeTypeAndTheOtherKind) {
  ReferenceOptions o;
  EXPECT_EQ(reference_error([&] { set_reference_option(o, "--samples", int64_t{0}); }),
            "--samples: 0 is out of range [1, 2147483647]");
  EXPECT_EQ(reference_error([&] { set_reference_option(o, "flat_subdiv", int64_t{257}); }),
            "flat_subdiv: 257 is out of range [1, 256]");
  EXPECT_EQ(reference_error([&] { set_reference_option(o, "kind", std::string("exact")); }),
            "kind: 'exact' is not one of flat, montecarlo");
  EXPECT_EQ(reference_error([&] { set_reference_option(o, "ff_tol", std::string("1")); }),
            "ff_tol: takes a number");
  EXPECT_EQ(reference_error([&] { set_reference_option(o, "no_such", int64_t{1}); }),
            "no_such: unknown option");
  set_reference_option(o, "samples", int64_t{8});
  EXPECT_EQ(reference_error([&] { check_reference_options(o); }),
            "samples: applies to the montecarlo kind only, not to flat: add --kind montecarlo "
            "or leave it out");
  set_reference_option(o, "kind", std::string("montecarlo"));
  EXPECT_EQ(reference_error([&] { check_reference_options(o); }), "");
  EXPECT_EQ(o.kind, ReferenceKind::montecarlo);
  EXPECT_EQ(o.montecarlo.samples, 8);
}

TEST(ReferenceOptionsTable, NoEmitterIsAnInputErrorForEveryKind) {
  Scene dark = load_scene("furnace");
  for (Patch& p : dark.patches) p.E = RGB::Zero();
  ASSERT_FALSE(dark.has_emitter());
  ReferenceOptions o;
  o.points.total = 0;
  o.flat_subdiv = 1;
  for (const ReferenceKind kind : {ReferenceKind::flat, ReferenceKind::montecarlo}) {
    o.kind = kind;
    EXPECT_NE(reference_error([&] { make_reference(dark, o); }).find("the scene has no emitter"),
              std::string::npos)
        << name_of(kind);
  }
  EXPECT_NE(reference_error([&] { make_montecarlo_reference(dark, o); }), "");
}

}  // namespace
}  // namespace hrad
