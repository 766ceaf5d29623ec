#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "medskel/app/report.h"
#include "medskel/app/run.h"
#include "medskel/common/error.h"
#include "medskel/common/shapes.h"
#include "medskel/io/cloud_io.h"
#include "medskel/io/mesh_io.h"
#include "test_support.h"

using namespace medskel;

namespace {
std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

// A run's report.json reads back into the type and writes out to the same bytes; the batch's
// summary reads the same numbers.
TEST(RunReport, ReportJsonRoundTripsThroughTheType) {
  const std::string dir = test::tempDir();
  saveMesh(dir + "/torus.ply", shapes::torus(1, 0.3, 32, 12));
  PipelineConfig config = defaultConfig();
  config.render = false;
  app::RunSettings settings;
  settings.quiet = true;
  settings.exports = {"swc"};
  settings.command_line = {"medskel_pipeline", "torus.ply", "out"};
  const app::ReportSummary summary =
      app::runItem(dir + "/torus.ply", dir + "/out", config, settings);
  const std::string text = readText(dir + "/out/report.json");
  const app::RunReport r = app::RunReport::fromJson(text, "report.json");
  EXPECT_EQ(r.toJson(), text);
  EXPECT_EQ(r.input.genus, 1);
  EXPECT_EQ(r.outputs.graph_cycles, 1);
  EXPECT_EQ(r.last_stage, "curve_skeleton");
  EXPECT_EQ(r.exported, std::vector<std::string>{"curve_skeleton.swc"});
  EXPECT_EQ(r.swc_cut_edges.size(), 1u);  // the circle is cut once to make a tree
  EXPECT_EQ(r.branches.size(), 1u);
  EXPECT_TRUE(r.branches[0].closed);
  const app::ReportSummary s = app::readReportSummary(dir + "/out/report.json");
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(s.genus, 1);
  EXPECT_EQ(s.graph_cycles, 1);
  EXPECT_EQ(s.config_sha256, app::configSha256(config, settings.exports));
  EXPECT_EQ(s.vertices, summary.vertices);
}

// A cloud's report (the cloud section, with the genus check's surface) reads back the same.
TEST(RunReport, CloudReportRoundTrips) {
  const std::string dir = test::tempDir();
  shapes::CloudSampling s;
  s.points = 4000;
  s.normals = false;
  savePointCloud(dir + "/torus.xyz", shapes::sampleCloud(shapes::torus(1, 0.3, 96, 32), s));
  PipelineConfig config = defaultConfig();
  config.render = false;
  config.params.cloud.poisson_depth = 5;
  app::RunSettings settings;
  settings.quiet = true;
  app::runItem(dir + "/torus.xyz", dir + "/out", config, settings);
  const std::string text = readText(dir + "/out/report.json");
  const app::RunReport r = app::RunReport::fromJson(text, "report.json");
  EXPECT_EQ(r.toJson(), text);
  EXPECT_TRUE(r.cloud.present);
  EXPECT_EQ(r.cloud.surface_genus, 1);
  EXPECT_EQ(r.cloud.check_depth, 4);
  EXPECT_EQ(r.cloud.check_genus, 1);
  EXPECT_EQ(r.cloud.check_components, 1);
  EXPECT_EQ(r.cloud.normal_neighbours, 16);  // a clean cloud: normal_neighbours
  EXPECT_FALSE(r.cloud.normals_given);
  EXPECT_EQ(r.cloud.shell_half_thickness, 0);

  // A flat patch with normals (+z): its surface stays open and a shell replaces it; its
  // normals are given, or left out by cloud.use_given_normals.
  PointSet patch;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      patch.points.emplace_back(i / 30.0 - 1 + 0.004 * (j % 3), j / 30.0 - 1, 0);
      patch.normals.emplace_back(0, 0, 1);
    }
  savePointCloud(dir + "/patch.xyz", patch);
  for (bool use : {true, false}) {
    config.params.cloud.use_given_normals = use;
    app::runItem(dir + "/patch.xyz", dir + "/patch", config, settings);
    const std::string patch_text = readText(dir + "/patch/report.json");
    const app::RunReport p = app::RunReport::fromJson(patch_text, "report.json");
    EXPECT_EQ(p.toJson(), patch_text);
    EXPECT_EQ(p.cloud.normals_given, use);
    EXPECT_FALSE(p.cloud.encloses_volume);
    EXPECT_GT(p.cloud.shell_half_thickness, 0);
    EXPECT_EQ(p.cloud.surface.rfind("shell ", 0), 0u) << p.cloud.surface;
  }
}

// A stage-1 report has no geodesic, graph or branch sections, and says so after a round trip;
// non-finite numbers are written as null and read back as NaN.
TEST(RunReport, PartialReportsAndNonFiniteNumbers) {
  app::RunReport r;
  r.tool = "medskel_medial_axis";
  r.last_stage = "medial";
  r.input.path = "x.ply";
  r.figures.mean_iterations = std::nan("");
  r.parameters = {{"medial", "max_iterations", "30"}, {"run", "exports", "[vtp, swc]"}};
  const std::string text = r.toJson();
  EXPECT_NE(text.find("\"mean_iterations\": null"), std::string::npos);
  EXPECT_NE(text.find("\"exports\": [\"vtp\", \"swc\"]"), std::string::npos);
  EXPECT_EQ(text.find("\"geodesic\""), std::string::npos);
  EXPECT_EQ(text.find("\"branches\""), std::string::npos);
  const app::RunReport back = app::RunReport::fromJson(text, "r.json");
  EXPECT_TRUE(std::isnan(back.figures.mean_iterations));
  EXPECT_FALSE(back.figures.has_geodesic);
  EXPECT_FALSE(back.has_branches);
  EXPECT_FALSE(back.outputs.has_graph);
  EXPECT_EQ(back.toJson(), text);
}

// What is not a report is refused with the file's name; a summary of it is not ok.
TEST(RunReport, WhatIsNotAReportIsRefused) {
  for (const std::string text : {"", "[1, 2]", "{\"tool\": \"x\"}", "{not json"}) {
    SCOPED_TRACE(text);
    try {
      app::RunReport::fromJson(text, "bad/report.json");
      FAIL() << "accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("bad/report.json"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(app::readReportSummary(test::tempDir() + "/missing/report.json").ok);
  // Strings survive the trip, control characters and all.
  app::RunReport r;
  r.tool = "t";
  r.input.path = "a \"b\"\n\tc\\d";
  r.warnings = {"w\x01"};
  const app::RunReport back = app::RunReport::fromJson(r.toJson(), "r.json");
  EXPECT_EQ(back.input.path, r.input.path);
  EXPECT_EQ(back.warnings, r.warnings);
}
