#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>

#include "medskel/common/error.h"
#include "medskel/config/batch.h"
#include "medskel/config/config.h"
#include "medskel/pipeline/pipeline.h"
#include "test_support.h"

using namespace medskel;

namespace {
std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = test::tempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}
// The error message of applyConfigYaml on `text`, or "" if none.
std::string errorOf(const std::string& text) {
  PipelineConfig c;
  try {
    applyConfigYaml(c, text, "my.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
void expectContains(const std::string& msg, std::initializer_list<const char*> parts) {
  EXPECT_FALSE(msg.empty());
  for (const char* p : parts)
    EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}
}  // namespace

// config/default.yaml (the file), the compiled-in copy and the structs' defaults agree.
TEST(Config, DefaultYamlMatchesTheStructDefaults) {
  const std::string from_structs = toYaml(PipelineConfig());
  EXPECT_EQ(toYaml(defaultConfig()), from_structs);
  const std::string file = std::string(MEDSKEL_SOURCE_DIR) + "/config/default.yaml";
  EXPECT_EQ(toYaml(loadConfigFile(file)), from_structs);
  // Every parameter is written out in the file (not merely defaulted).
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int count = 0;
  forEachParameter(PipelineConfig(),
                   [&](const std::string&, const std::string& key, const std::string&) {
                     EXPECT_NE(text.find("  " + key + ":"), std::string::npos) << key;
                     ++count;
                   });
  EXPECT_EQ(count, 60);  // with run.exports, medial.warm_start, medial.triangles, curve.singular_*,
                         // curve.noise_*, curve.tip_containment, curve.branch_overlap, and the
                         // twenty-five cloud.* keys
}

// Each stage class's defaults are the pipeline's and config/default.yaml's: the class
// parameters overwrite a configuration loaded from the file, which must come out unchanged.
TEST(Config, StageClassDefaultsAreThePipelinesAndTheFiles) {
  const PipelineConfig file =
      loadConfigFile(std::string(MEDSKEL_SOURCE_DIR) + "/config/default.yaml");
  PipelineConfig c = file;
  static_cast<ShrinkingBallParameters&>(c.params.medial) =
      ShrinkingBallMedialAxis<pcl::PointNormal>().getParameters();
  static_cast<GeodesicImportanceParameters&>(c.params.geodesic) =
      GeodesicImportance().getParameters();
  c.params.surface = SurfaceSkeletonReconstruction().getParameters();
  static_cast<CurveSkeletonAdvectionParameters&>(c.params.curve) =
      CurveSkeletonAdvection().getParameters();
  static_cast<CurveSkeletonGraphParameters&>(c.params.curve) = CurveSkeletonGraph().getParameters();
  EXPECT_EQ(toYaml(c), toYaml(file));
  // The angles reach the class in radians, as the pipeline sets them.
  ShrinkingBallMedialAxis<pcl::PointNormal> sb;
  EXPECT_EQ(sb.getDenoisePlanarAngle(), file.params.medial.denoise_planar_deg * kDegree);
  // A changed value shows: the comparison above can fail.
  c.params.curve.node_spacing *= 2;
  EXPECT_NE(toYaml(c), toYaml(file));
}

// Every key of the schema comes from a Parameters struct's describe(), range included.
TEST(Config, RangesComeFromTheParameterStructs) {
  expectContains(errorOf("curve:\n  singular_neighbours: 1\n"),
                 {"curve.singular_neighbours", "[2, 1000]"});
  expectContains(errorOf("curve:\n  node_spacing: 0\n"), {"curve.node_spacing", "(0, 1]"});
  expectContains(errorOf("medial:\n  max_iterations: 0\n"),
                 {"medial.max_iterations", "[1, 10000]"});
  EXPECT_EQ(errorOf("medial:\n  warm_start: false\ncurve:\n  singular_cosine: -0.5\n"), "");
}

TEST(Config, PresetsLoadAndDiffer) {
  const std::string dir = std::string(MEDSKEL_SOURCE_DIR) + "/config/";
  const PipelineConfig fast = loadConfigFile(dir + "fast.yaml"),
                       precise = loadConfigFile(dir + "precise.yaml");
  EXPECT_NE(toYaml(fast), toYaml(defaultConfig()));
  EXPECT_NE(toYaml(precise), toYaml(defaultConfig()));
  EXPECT_GT(precise.params.curve.max_iterations, fast.params.curve.max_iterations);
}

TEST(Config, ValuesAreApplied) {
  PipelineConfig c;
  applyConfigYaml(c,
                  "medial:\n  max_iterations: 12\ncurve:\n  node_spacing: 0.02\n  singular_only: "
                  "false\nrun:\n  render: no\n",
                  "x");
  EXPECT_EQ(c.params.medial.max_iterations, 12);
  EXPECT_DOUBLE_EQ(c.params.curve.node_spacing, 0.02);
  EXPECT_FALSE(c.params.curve.singular_only);
  EXPECT_FALSE(c.render);
  applyConfigOverride(c, "surface.importance_threshold=0.25");
  EXPECT_DOUBLE_EQ(c.params.surface.importance_threshold, 0.25);
}

TEST(Config, UnknownKeysNameKeyFileLineAndAllowedKeys) {
  expectContains(errorOf("medial:\n  max_iterations: 3\n  max_iteration: 4\n"),
                 {"my.yaml:3", "unknown key 'medial.max_iteration'", "allowed in 'medial'",
                  "max_iterations", "contact_tolerance"});
  expectContains(errorOf("curves:\n  epsilon: 1\n"),
                 {"my.yaml:1", "unknown section 'curves'", "allowed", "curve"});
}

TEST(Config, WrongTypesAndRangesNameKeyValueAndAllowed) {
  expectContains(errorOf("medial:\n  max_iterations: many\n"),
                 {"my.yaml:2", "medial.max_iterations", "'many'", "integer"});
  expectContains(errorOf("medial:\n  max_iterations: 2.5\n"),
                 {"medial.max_iterations", "'2.5'", "integer"});
  expectContains(errorOf("curve:\n  node_spacing: 0\n"),
                 {"curve.node_spacing = 0", "out of range", "(0, 1]"});
  expectContains(errorOf("surface:\n  importance_threshold: 1.5\n"),
                 {"surface.importance_threshold = 1.5", "[0, 1]"});
  expectContains(errorOf("geodesic:\n  euclidean_guidance: maybe\n"),
                 {"geodesic.euclidean_guidance", "'maybe'", "boolean"});
  expectContains(errorOf("medial: [1, 2\n"), {"my.yaml", "YAML syntax error"});
  expectContains(errorOf("medial:\n  max_iterations: [1, 2]\n"),
                 {"medial.max_iterations", "single value"});
  PipelineConfig c;
  try {
    applyConfigOverride(c, "curve.nodes=3");
    ADD_FAILURE();
  } catch (const Error& e) {
    expectContains(e.what(), {"--set curve.nodes=3", "unknown key 'curve.nodes'", "node_spacing"});
  }
  EXPECT_THROW(applyConfigOverride(c, "novalue"), Error);
  EXPECT_THROW(applyConfigOverride(c, "run.threads=-1"), Error);
}

TEST(Batch, ManifestEntriesAndErrors) {
  const std::string path = writeFile(
      "manifest.yaml", "- a.off\n- input: /abs/b.obj\n  set:\n    curve.node_spacing: 0.02\n");
  const auto items = loadBatchManifest(path);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].input, test::tempDir() + "/a.off");
  EXPECT_EQ(items[1].input, "/abs/b.obj");
  ASSERT_EQ(items[1].overrides.size(), 1u);
  EXPECT_EQ(items[1].overrides[0], "curve.node_spacing=0.02");
  try {
    loadBatchManifest(writeFile("bad.yaml", "- a.off\n- inpt: b.off\n"));
    ADD_FAILURE();
  } catch (const Error& e) {
    expectContains(e.what(), {"bad.yaml:2", "unknown key 'inpt'", "input, set"});
  }
  EXPECT_THROW(loadBatchManifest(writeFile("map.yaml", "input: a.off\n")), Error);
  EXPECT_THROW(loadBatchManifest(test::tempDir() + "/missing.yaml"), Error);
}

// Hostile configurations (issue 15): each was accepted, ran with the defaults or took gigabytes.
TEST(ConfigHostile, RepeatedKeysAndSectionsAreRefused) {
  expectContains(errorOf("curve:\n  epsilon: 0.1\n  epsilon: 0.2\n"),
                 {"my.yaml:3", "'curve.epsilon' appears twice"});
  expectContains(errorOf("curve:\n  epsilon: 0.1\nrun:\n  threads: 1\ncurve:\n  thinness: 0.5\n"),
                 {"my.yaml:5", "section 'curve' appears twice"});
  // A non-scalar key was a yaml-cpp "bad conversion" without the file's name.
  expectContains(errorOf("[a, b]: 1\n"), {"my.yaml:1", "section name"});
  expectContains(errorOf("curve:\n  [a]: 1\n"), {"my.yaml:2", "a key in 'curve'"});
}

TEST(ConfigHostile, InfinityAndNaNAreNotNumbers) {
  // Bare 'inf' in report.json made it invalid JSON.
  for (const char* v : {"inf", "-inf", ".inf", "nan", "1e999"}) {
    SCOPED_TRACE(v);
    PipelineConfig c;
    EXPECT_THROW(applyConfigOverride(c, std::string("geodesic.exact_max_mvisits=") + v), Error);
    EXPECT_THROW(applyConfigOverride(c, std::string("medial.initial_radius=") + v), Error);
  }
  expectContains(errorOf("geodesic:\n  exact_max_mvisits: .inf\n"),
                 {"my.yaml:2", "not a finite number"});
}

TEST(ConfigHostile, OnlyRegularFilesOfBoundedSizeAreRead) {
  auto expectLoadError = [](const std::string& path, const char* problem, bool manifest) {
    try {
      if (manifest)
        loadBatchManifest(path);
      else
        loadConfigFile(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
      expectContains(e.what(), {path.c_str(), problem});
    }
  };
  // A directory once ran with the defaults; a FIFO blocked for ever.
  expectLoadError(test::tempDir(), "is a directory", false);
  expectLoadError(test::tempDir(), "is a directory", true);
  const std::string fifo = test::tempDir() + "/fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectLoadError(fifo, "not a regular file", false);
  expectLoadError(fifo, "not a regular file", true);
  std::remove(fifo.c_str());
  // A 50 MB YAML list took more than 8 GB.
  std::string big = "# padding\n";
  while (big.size() <= kMaxConfigBytes) big += "# " + std::string(1000, 'x') + "\n";
  expectLoadError(writeFile("big.yaml", big), "larger than the limit", false);
  std::string list;
  while (list.size() <= kMaxManifestBytes) list += "- m" + std::to_string(list.size()) + ".ply\n";
  expectLoadError(writeFile("big_manifest.yaml", list), "larger than the limit", true);
  // A manifest entry with a repeated key.
  expectLoadError(writeFile("dup.yaml", "- input: a.ply\n  input: b.ply\n"), "appears twice", true);
}

// The configuration fuzzer's corpus (seeds and former crashes) applies or is refused cleanly.
TEST(FuzzCorpus, EveryConfigurationAppliesOrIsRefusedCleanly) {
  const std::string dir = std::string(MEDSKEL_SOURCE_DIR) + "/test/fuzz/corpus/config";
  DIR* d = ::opendir(dir.c_str());
  ASSERT_NE(d, nullptr) << dir;
  int files = 0;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name[0] == '.') continue;
    std::ifstream in(dir + "/" + name, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    PipelineConfig c;
    try {
      applyConfigYaml(c, text, name);
    } catch (const Error& err) {
      EXPECT_NE(name.compare(0, 5, "crash"), 0) << "a seed was refused: " << err.what();
    }
    ++files;
  }
  ::closedir(d);
  EXPECT_GE(files, 4);
}

// Printed values are the shortest text that reads back exactly (0.1, not 0.10000000000000001).
TEST(Config, PrintedNumbersAreShortestRoundTrip) {
  PipelineConfig c;
  applyConfigOverride(c, "curve.thinness=0.1");
  applyConfigOverride(c, "curve.epsilon=1e-5");
  const std::string yaml = toYaml(c);
  EXPECT_NE(yaml.find("  thinness: 0.1\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("  epsilon: 1e-05\n"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("0000000"), std::string::npos) << yaml;
  PipelineConfig back;
  applyConfigYaml(back, yaml, "printed");
  EXPECT_EQ(toYaml(back), yaml);
}

// run.exports: a YAML list or comma-separated words, each a known format, repeats once.
TEST(Config, ExportsAreAListOfKnownFormats) {
  PipelineConfig c;
  applyConfigYaml(c, "run:\n  exports: [swc, vtp, swc]\n", "my.yaml");
  EXPECT_EQ(c.exports, (std::vector<std::string>{"swc", "vtp"}));
  applyConfigOverride(c, "run.exports=graphml,polyline");
  EXPECT_EQ(c.exports, (std::vector<std::string>{"graphml", "polyline"}));
  EXPECT_NE(toYaml(c).find("  exports: [graphml, polyline]\n"), std::string::npos);
  applyConfigYaml(c, "run:\n  exports: []\n", "my.yaml");
  EXPECT_TRUE(c.exports.empty());
  expectContains(errorOf("run:\n  exports: [swc, obj]\n"),
                 {"my.yaml:2", "run.exports: 'obj' is not one of vtp, swc, graphml, polyline"});
  PipelineConfig d;
  EXPECT_THROW(applyConfigOverride(d, "run.exports=stl"), Error);
}

// The presets are found by name, compiled in, and equal the files in config/.
TEST(Config, PresetsAreFoundByName) {
  for (const char* name : {"fast", "precise", "default"}) {
    SCOPED_TRACE(name);
    const std::string file = std::string(MEDSKEL_SOURCE_DIR) + "/config/" + name + ".yaml";
    EXPECT_EQ(toYaml(loadConfigFile(name)), toYaml(loadConfigFile(file)));
  }
  EXPECT_NE(toYaml(loadConfigFile("fast")), toYaml(defaultConfig()));
  EXPECT_THROW(loadConfigFile("fastest"), Error);
}
