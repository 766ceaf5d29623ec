#include "medskel/common/shapes.h"
#include "medskel/pipeline/pipeline.h"
#include "medskel/render/render.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <cstdlib>

using namespace medskel;

TEST(ImportanceColour, BlueToRed) {
  double c[3];
  importanceColour(0.0, c);
  EXPECT_EQ(c[0], 0.0); EXPECT_EQ(c[1], 0.0); EXPECT_EQ(c[2], 1.0);
  importanceColour(1.0, c);
  EXPECT_EQ(c[0], 1.0); EXPECT_EQ(c[1], 0.0); EXPECT_EQ(c[2], 0.0);
  importanceColour(0.5, c);
  EXPECT_EQ(c[0], 0.0); EXPECT_EQ(c[1], 1.0); EXPECT_EQ(c[2], 0.0);
}

namespace {
struct PixelStats {
  int width = 0, height = 0;
  long non_background = 0, blue = 0, red = 0;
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
      if (r < 245 || g < 245 || b < 245) ++s.non_background;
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
  const auto files = renderPictures(test::tempDir(), mesh, r.surface_skeleton, *r.medial, r.curve_skeleton, opt);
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
