#include <crease/pipeline.hpp>
#include <gtest/gtest.h>

using namespace crease;

namespace {
Registry& test_registry() {
  static Registry r({CREASE_TEST_PLUGIN_DIR});
  return r;
}
std::string fixture(const std::string& name) { return std::string(CREASE_TEST_FIXTURES) + "/pipelines/" + name; }

// Loads a fixture that must fail; returns its diagnostics.
std::vector<Diagnostic> errors_of(const std::string& name) {
  try {
    auto spec = load_pipeline(fixture(name), test_registry());
    Pipeline p(spec);
  } catch (const ConfigError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << name << " loaded without errors";
  return {};
}
bool has(const std::vector<Diagnostic>& ds, int line, const std::string& key, const std::string& text) {
  for (const auto& d : ds)
    if (d.line == line && d.key == key && d.message.find(text) != std::string::npos) return true;
  std::string all;
  for (const auto& d : ds) all += "\n  " + d.str();
  ADD_FAILURE() << "no diagnostic at line " << line << " key '" << key << "' containing '" << text << "'; got:" << all;
  return false;
}
}  // namespace

TEST(Pipeline, GoodDescriptorWithIncludeAndOverrides) {
  auto spec = load_pipeline(fixture("good.yaml"), test_registry());
  ASSERT_EQ(spec.stages.size(), 2u);
  EXPECT_EQ(spec.stages[0].id, "first");
  EXPECT_EQ(spec.stages[1].id, "second");
  EXPECT_NE(spec.stages[1].file.find("parts/more.yaml"), std::string::npos);
  EXPECT_DOUBLE_EQ(spec.stages[1].params.real("gain"), 3.0);  // override from the include
  EXPECT_EQ(spec.stages[0].params.integer("repeat"), 1);      // default
  EXPECT_EQ(spec.stages[0].binding.inputs.at("cloud").key, "source.cloud");
  EXPECT_EQ(spec.stages[0].binding.inputs.at("plane").key, "");  // optional, unconnected
  Pipeline p(spec);
  Frame f;
  int frames = 0;
  while (p.next(f)) {
    p.process(f, "");
    EXPECT_DOUBLE_EQ(f.get<Scalar>("first.count").value, 24.0);
    EXPECT_DOUBLE_EQ(f.get<Scalar>("second.count").value, 36.0);
    ASSERT_EQ(f.timings.size(), 3u);  // source + 2 stages
    EXPECT_EQ(f.timings[1].stage_id, "first");
    ++frames;
  }
  EXPECT_EQ(frames, 2);
}

TEST(Pipeline, UnknownPluginListsKnownAndNearest) {
  auto ds = errors_of("unknown_plugin.yaml");
  ASSERT_EQ(ds.size(), 1u);
  has(ds, 6, "plugin", "unknown plugin 'prob'");
  EXPECT_NE(ds[0].message.find("did you mean 'probe'"), std::string::npos);
  EXPECT_NE(ds[0].message.find("plane_maker"), std::string::npos);
  EXPECT_EQ(ds[0].stage_id, "s");
  EXPECT_NE(ds[0].str().find("unknown_plugin.yaml:6:13: stage 's' (prob): key 'plugin':"), std::string::npos) << ds[0].str();
}

TEST(Pipeline, UnknownParameter) {
  auto ds = errors_of("unknown_param.yaml");
  ASSERT_EQ(ds.size(), 1u);
  has(ds, 9, "gian", "did you mean 'gain'");
}

TEST(Pipeline, MissingRequiredParameter) {
  auto ds = errors_of("missing_param.yaml");
  ASSERT_EQ(ds.size(), 1u);
  has(ds, 8, "label", "missing required parameter");
}

TEST(Pipeline, WrongType) { has(errors_of("wrong_type.yaml"), 9, "repeat", "expected an integer"); }
TEST(Pipeline, OutOfRange) { has(errors_of("out_of_range.yaml"), 9, "gain", "out of range"); }
TEST(Pipeline, BadChoice) { has(errors_of("bad_choice.yaml"), 7, "mode", "'c' is not one of: a b"); }
TEST(Pipeline, UnconnectedInput) {
  has(errors_of("unconnected.yaml"), 8, "inputs.cloud", "'nowhere.cloud' is not an output of an earlier stage");
}
TEST(Pipeline, TypeMismatchByName) {
  has(errors_of("type_mismatch.yaml"), 7, "inputs.cloud", "type mismatch: input 'cloud' is a cloud but the latest output of that name, 'maker.cloud', is a plane");
}
TEST(Pipeline, TypeMismatchExplicit) {
  has(errors_of("explicit_mismatch.yaml"), 10, "inputs.cloud", "is a cloud but 'maker.plane' is a plane");
}
TEST(Pipeline, YamlSyntaxErrorNamesFileAndLine) {
  auto ds = errors_of("syntax_error.yaml");
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_NE(ds[0].file.find("syntax_error.yaml"), std::string::npos);
  EXPECT_GT(ds[0].line, 0);
  EXPECT_NE(ds[0].message.find("YAML syntax error"), std::string::npos);
}
TEST(Pipeline, UnknownKeys) {
  auto ds = errors_of("unknown_key.yaml");
  has(ds, 3, "sauce", "unknown key in the pipeline");
  has(ds, 8, "parms", "unknown key in a stage");
}
TEST(Pipeline, AllErrorsAtOnce) {
  auto ds = errors_of("many_errors.yaml");
  EXPECT_EQ(ds.size(), 4u);  // gain out of range, unknown labl, missing label, unknown plugin
  has(ds, 7, "gain", "out of range");
  has(ds, 10, "labl", "unknown parameter");
  has(ds, 12, "plugin", "unknown plugin 'nosuch'");
}
TEST(Pipeline, DuplicateId) { has(errors_of("duplicate_id.yaml"), 8, "id", "duplicate stage id"); }
TEST(Pipeline, SourceMustBeASource) { has(errors_of("source_is_stage.yaml"), 3, "plugin", "not a source"); }
TEST(Pipeline, MissingFile) {
  auto ds = errors_of("does_not_exist.yaml");
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_NE(ds[0].message.find("cannot read"), std::string::npos);
}

TEST(Pipeline, StageEndsFrameWithReason) {
  Pipeline p(load_pipeline(fixture("ends_frame.yaml"), test_registry()));
  Frame f;
  ASSERT_TRUE(p.next(f));
  p.process(f, "");
  EXPECT_TRUE(f.ended);
  EXPECT_EQ(f.status, "nothing_to_grasp");
  EXPECT_EQ(f.reason, "probe ended the frame");
  EXPECT_EQ(f.ended_by, "s");
  EXPECT_FALSE(f.has("never.count"));
  EXPECT_TRUE(f.has("s.count"));  // outputs before the end are kept
}

// A stage that asks to look again gets the view from where it asked the camera to move, and
// every stage runs on it; a camera that cannot move leaves the frame with the stage's status.
TEST(Pipeline, LookAgainRunsTheStagesOnTheMovedView) {
  Pipeline p(load_pipeline(fixture("looks_again.yaml"), test_registry()));
  Frame f;
  ASSERT_TRUE(p.next(f));
  p.process(f, "");
  EXPECT_EQ(f.status, "ok") << f.reason;
  EXPECT_EQ(f.looks, 2);  // 1 m: look; 1.5 m: look; 2 m: seen
  EXPECT_FLOAT_EQ(f.get<Cloud>(p.spec().source.id + ".cloud").points[0].z(), 2.0f);
  EXPECT_TRUE(f.has("after.count"));
  EXPECT_EQ(f.name, "probe_1");
  int stage_runs = 0;
  for (const auto& t : f.timings) stage_runs += t.stage_id == "s";
  EXPECT_EQ(stage_runs, 3) << "the stages ran on each view, and the timings keep all three";

  // Nearer than 2.2 m after the most looks a frame gets: it stays look_again.
  auto spec = load_pipeline(fixture("looks_again.yaml"), test_registry());
  spec.stages[0].params.set("look_nearer_than", 2.2);
  Pipeline limited(spec);
  ASSERT_TRUE(limited.next(f));
  limited.process(f, "");
  EXPECT_EQ(f.status, "look_again");
  EXPECT_EQ(f.looks, Pipeline::kMaxLooks);
  EXPECT_FALSE(f.has("after.count"));

  // A source that cannot move its camera: the stage's status and reason, no second view.
  spec = load_pipeline(fixture("looks_again.yaml"), test_registry());
  spec.source.params.set("movable", false);
  Pipeline fixed(spec);
  ASSERT_TRUE(fixed.next(f));
  fixed.process(f, "");
  EXPECT_EQ(f.status, "look_again");
  EXPECT_EQ(f.looks, 0);
  EXPECT_NE(f.reason.find("too near: 1.0"), std::string::npos) << f.reason;
  ASSERT_TRUE(f.look_request);
  EXPECT_DOUBLE_EQ(f.look_request->translation().z(), -0.5);

  // A verdict with a look request (end_frame_or_look_again): looked at again when the camera
  // moves, the verdict kept when it cannot or after the most looks.
  for (const bool movable : {true, false})
    for (const double nearer : {1.8, 2.2}) {
      spec = load_pipeline(fixture("looks_again.yaml"), test_registry());
      spec.stages[0].params.set("look_verdict", std::string("registration_failed"));
      spec.stages[0].params.set("look_nearer_than", nearer);
      spec.source.params.set("movable", movable);
      Pipeline verdict(spec);
      ASSERT_TRUE(verdict.next(f));
      verdict.process(f, "");
      const bool seen = movable && nearer < 2.0;
      EXPECT_EQ(f.status, seen ? "ok" : "registration_failed") << movable << " " << nearer << ": " << f.reason;
      EXPECT_EQ(f.looks, movable ? (seen ? 2 : Pipeline::kMaxLooks) : 0);
      EXPECT_EQ(f.has("after.count"), seen);
    }
}

namespace {
// An application's camera (a task's arm-mounted camera): a 4x3 cloud 1 m away that it moves when
// asked; it counts how often it moved and must not be configured by the pipeline.
class AppCamera final : public Source {
 public:
  void configure(const ParamValues&) override { throw Error("an application's camera is configured by the application"); }
  bool next(Cloud& c) override {
    if (read_) return false;
    read_ = true;
    c = Cloud();
    c.origin = "app";
    c.width = 4;
    c.height = 3;
    for (int k = 0; k < 12; ++k) c.points.emplace_back(0.1f * (k % 4), 0.1f * (k / 4), 1.0f);
    last_ = c;
    return true;
  }
  bool look_again(const Eigen::Isometry3d& X_SN, Cloud& c) override {
    ++moves;
    c = last_;
    for (auto& p : c.points) p = X_SN.inverse().cast<float>() * p;
    last_ = c;
    return true;
  }
  std::string frame_name() const override { return "app_view"; }
  int moves = 0;

 private:
  bool read_ = false;
  Cloud last_;
};
}  // namespace

// The application's camera takes the descriptor source's place: the frames are its own, and it
// moves when a stage asks to look again although the descriptor's source could not.
TEST(Pipeline, AnApplicationsCameraTakesTheSourcesPlace) {
  auto spec = load_pipeline(fixture("looks_again.yaml"), test_registry());
  spec.source.params.set("movable", false);
  auto camera = std::make_shared<AppCamera>();
  Pipeline p(spec, camera);
  Frame f;
  ASSERT_TRUE(p.next(f));
  EXPECT_EQ(f.name, "app_view");
  p.process(f, "");
  EXPECT_EQ(f.status, "ok") << f.reason;
  EXPECT_EQ(f.looks, 2);
  EXPECT_EQ(camera->moves, 2);
  EXPECT_FLOAT_EQ(f.get<Cloud>(spec.source.id + ".cloud").points[0].z(), 2.0f);
  EXPECT_FALSE(p.next(f)) << "the application's camera decides when the stream ends";
  EXPECT_THROW(Pipeline null_camera(spec, nullptr), Error);
}

TEST(Pipeline, StageExceptionNamesStage) {
  Pipeline p(load_pipeline(fixture("fails.yaml"), test_registry()));
  Frame f;
  ASSERT_TRUE(p.next(f));
  try {
    p.process(f, "");
    FAIL() << "no exception";
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("stage 's' (probe) failed on frame 'probe_1': probe asked to fail"), std::string::npos) << e.what();
  }
}

TEST(Pipeline, EmptyCloudFromSourceIsRefused) {
  Pipeline p(load_pipeline(fixture("broken_source.yaml"), test_registry()));
  Frame f;
  try {
    p.next(f);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
}
