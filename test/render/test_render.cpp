#include <gtest/gtest.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "medskel/common/shapes.h"
#include "medskel/pipeline/pipeline.h"
#include "medskel/render/render.h"
#include "test_support.h"

using namespace medskel;

TEST(ImportanceColour, BlueToRed) {
  double c[3];
  importanceColour(0.0, c);
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 0.0);
  EXPECT_EQ(c[2], 1.0);
  importanceColour(1.0, c);
  EXPECT_EQ(c[0], 1.0);
  EXPECT_EQ(c[1], 0.0);
  EXPECT_EQ(c[2], 0.0);
  importanceColour(0.5, c);
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 1.0);
  EXPECT_EQ(c[2], 0.0);
}

TEST(PercentileRange, InterpolatesOrderStatisticsAndSkipsNonFinite) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  v.push_back(std::nan(""));
  const ColourRange r = percentileRange(v, 2, 98);
  EXPECT_NEAR(r.low, 2.98, 1e-12);  // 1 + 0.02 x 99
  EXPECT_NEAR(r.high, 98.02, 1e-12);
  const ColourRange c = percentileRange({5, 5, 5}, 2, 98);
  EXPECT_EQ(c.low, 5);
  EXPECT_EQ(c.high, 6);
}

// The longest axis runs across, the second up; the extents are the shape's.
TEST(PrincipalViewFrame, LongestAxisAcrossSecondUp) {
  std::vector<Eigen::Vector3d> p;
  for (const auto& v : shapes::ellipsoid(0.5, 0.2, 3, 3).vertices)
    p.push_back(v + Eigen::Vector3d(7, 8, 9));
  const ViewFrame f = principalViewFrame(p, 0, 0);
  EXPECT_NEAR(std::abs(f.right.z()), 1, 1e-9);
  EXPECT_NEAR(std::abs(f.up.x()), 1, 1e-9);
  EXPECT_NEAR(std::abs(f.back.y()), 1, 1e-9);
  EXPECT_NEAR(f.width, 6, 1e-9);
  EXPECT_NEAR(f.height, 1, 1e-9);
  EXPECT_NEAR(f.depth, 0.4, 1e-9);
  EXPECT_NEAR((f.centre - Eigen::Vector3d(7, 8, 9)).norm(), 0, 1e-9);
  EXPECT_NEAR(f.right.dot(f.up), 0, 1e-12);
  EXPECT_NEAR(f.right.cross(f.up).dot(f.back), 1, 1e-12);  // right-handed
}

// A torus's surface skeleton is its core circle: nearly all of its M_S edges are drawn as
// tubes. An ellipsoid's is a sheet: nearly none.
TEST(CurveLikeEdges, CircleYesSheetNo) {
  {
    const TriangleMesh mesh = shapes::torus(1, 0.3, 64, 24);
    const auto r = runPipeline(mesh, PipelineParameters(), PipelineStage::SurfaceSkeleton);
    const auto edges = curveLikeEdges(r.surface_skeleton.mesh, 0.05);
    EXPECT_GT(edges.size(), r.surface_skeleton.mesh.faces.size() / 4);
  }
  {
    const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 3);
    const auto r = runPipeline(mesh, PipelineParameters(), PipelineStage::SurfaceSkeleton);
    const auto edges = curveLikeEdges(r.surface_skeleton.mesh, 0.05);
    EXPECT_LT(edges.size(),
              r.surface_skeleton.mesh.faces.size() / 20);  // the rim: measured 40 of 1280
  }
}

namespace {
struct PixelStats {
  int width = 0, height = 0;
  long non_background = 0, blue = 0, red = 0, green = 0, saturated = 0;
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30,
      y1 = -1;  ///< bounding box of the content, legend excluded
};
PixelStats readPng(const std::string& path) {
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  PixelStats s;
  int dims[3];
  img->GetDimensions(dims);
  s.width = dims[0];
  s.height = dims[1];
  const int comps = img->GetNumberOfScalarComponents();
  for (int y = 0; y < dims[1]; ++y)
    for (int x = 0; x < dims[0]; ++x) {
      const auto* p = static_cast<unsigned char*>(img->GetScalarPointer(x, y, 0));
      if (comps < 3) continue;
      const int r = p[0], g = p[1], b = p[2];
      const bool content = r < 245 || g < 245 || b < 245;
      if (content) ++s.non_background;
      if (content && x < (1.0 - kLegendWidth) * dims[0]) {
        s.x0 = std::min(s.x0, x);
        s.x1 = std::max(s.x1, x);
        s.y0 = std::min(s.y0, y);
        s.y1 = std::max(s.y1, y);
      }
      if (std::max({r, g, b}) - std::min({r, g, b}) > 120) ++s.saturated;
      if (g > 180 && r < 90 && b < 90) ++s.green;
      if (b > 180 && r < 60 && g < 120) ++s.blue;
      if (r > 180 && g < 90 && b < 60) ++s.red;
    }
  return s;
}
}  // namespace

// The three pictures exist, have the requested size, are not blank, and the medial points show
// both ends of the colour map (the ellipsoid's rho runs from ~0 at the rim to its maximum).
// ctest runs it with DISPLAY unset: the renderer starts its own Xvfb.
TEST(Render, PicturesAreDrawnWithTheColourMap) {
  const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 3);
  const auto r = runPipeline(mesh, PipelineParameters());
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  const auto files =
      renderPictures(test::tempDir(), mesh, r.surface_skeleton, *r.medial, r.curve_skeleton, opt);
  ASSERT_EQ(files.size(), 3u);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const PixelStats s = readPng(f);
    EXPECT_EQ(s.width, 640);
    EXPECT_EQ(s.height, 480);
    EXPECT_GT(s.non_background, 640 * 480 / 100) << "blank picture";
  }
  const PixelStats medial = readPng(test::tempDir() + "/medial_points.png");
  EXPECT_GT(medial.blue, 50);
  EXPECT_GT(medial.red, 5);
  const PixelStats curve = readPng(test::tempDir() + "/curve_skeleton.png");
  EXPECT_GT(curve.red, 100);  // the tubes (measured ~200 red pixels at 640 x 480)
}

namespace {
// Visible content that fills the frame without being cut: content spans at least 60% of the
// picture's width or height (left of the legend), and no content touches the border.
void expectFramed(const std::string& path, int width, int height) {
  SCOPED_TRACE(path);
  const PixelStats s = readPng(path);
  ASSERT_EQ(s.width, width);
  ASSERT_EQ(s.height, height);
  EXPECT_GT(s.non_background, width * height / 100) << "nearly blank";
  ASSERT_GE(s.x1, 0);
  EXPECT_GT(s.x0, 0) << "cut off at the left";
  EXPECT_GT(s.y0, 0) << "cut off at the bottom";
  EXPECT_LT(s.y1, height - 1) << "cut off at the top";
  const double span_x = (s.x1 - s.x0 + 1.0) / ((1.0 - kLegendWidth) * width),
               span_y = (s.y1 - s.y0 + 1.0) / height;
  EXPECT_GT(std::max(span_x, span_y), 0.6) << "the shape does not fill the frame";
}
}  // namespace

// A long thin shape standing along z (a bone, a cable) is framed whole and fills the picture;
// its thin skeleton still shows.
TEST(Render, LongShapeIsFramedWhole) {
  const TriangleMesh mesh = shapes::capsule(0.15, 3, 24, 6, 60);
  const auto r = runPipeline(mesh, PipelineParameters());
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  const std::string dir = test::tempDir() + "/long";
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  const auto files =
      renderPictures(dir, mesh, r.surface_skeleton, *r.medial, r.curve_skeleton, opt);
  ASSERT_EQ(files.size(), 3u);
  for (const auto& f : files) expectFramed(f, 640, 480);
  EXPECT_GT(readPng(dir + "/curve_skeleton.png").saturated, 640 * 480 / 200)
      << "the skeleton hardly shows";
}

// A torus's surface skeleton (its core circle) shows as a coloured ring, not a hairline: the
// hairline of one pixel around the ring would colour ~0.25% of the picture.
TEST(Render, CurveLikeSurfaceSkeletonIsVisible) {
  const TriangleMesh mesh = shapes::torus(1, 0.3, 96, 32);
  const auto r = runPipeline(mesh, PipelineParameters());
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  const std::string dir = test::tempDir() + "/torus";
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  renderPictures(dir, mesh, r.surface_skeleton, *r.medial, r.curve_skeleton, opt);
  for (const char* name : {"surface_skeleton.png", "medial_points.png", "curve_skeleton.png"})
    expectFramed(dir + "/" + name, 640, 480);
  const PixelStats s = readPng(dir + "/surface_skeleton.png");
  // The legend alone: its bar of ~0.12 x 0.3 x 640 by 0.8 x 480 pixels.
  const long legend = static_cast<long>((kLegendWidth - 0.02) * 0.3 * 640 * 0.8 * 480);
  EXPECT_GT(s.saturated - legend, 640 * 480 / 100);
}

// The colours span the importance percentiles: one extreme value does not turn every other
// point blue (with the maximum as the top of the scale, all but one point would be blue).
TEST(Render, OneExtremeValueDoesNotWashOutTheColours) {
  const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 3);
  auto r = runPipeline(mesh, PipelineParameters());
  pcl::PointCloud<MedialPoint> medial = *r.medial;
  float max_rho = 0;
  for (const auto& p : medial) max_rho = std::max(max_rho, p.importance);
  for (auto& p : medial)
    if (p.isValid()) {
      p.importance = 1000 * max_rho;
      break;
    }
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  const std::string dir = test::tempDir() + "/extreme";
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  renderPictures(dir, mesh, r.surface_skeleton, medial, r.curve_skeleton, opt);
  // Count the points' colours only (left of the legend).
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName((dir + "/medial_points.png").c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  long red = 0, green = 0, blue = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < (1.0 - kLegendWidth) * 640; ++x) {
      const auto* p = static_cast<unsigned char*>(img->GetScalarPointer(x, y, 0));
      if (p[0] > 180 && p[1] < 90 && p[2] < 60) ++red;
      if (p[1] > 180 && p[0] < 90 && p[2] < 90) ++green;
      if (p[2] > 180 && p[0] < 60 && p[1] < 120) ++blue;
    }
  EXPECT_GT(red, 50);
  EXPECT_GT(green, 50);
  EXPECT_GT(blue, 50);
}
