#include "medskel/render/render.h"

#include "medskel/common/error.h"
#include "medskel/render/x_display.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3D.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVertexGlyphFilter.h>
#include <vtkWindowToImageFilter.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace medskel {

void importanceColour(double t, double rgb[3]) {
  t = std::min(1.0, std::max(0.0, t));
  // Blue (0,0,1) -> cyan -> green -> yellow -> red (1,0,0): the hue ramp of the paper's figures.
  const double h = (1.0 - t) * 4.0;  // 4 = blue, 0 = red
  const int seg = std::min(3, static_cast<int>(h));
  const double f = h - seg;
  switch (seg) {
    case 0: rgb[0] = 1; rgb[1] = f; rgb[2] = 0; break;        // red -> yellow
    case 1: rgb[0] = 1 - f; rgb[1] = 1; rgb[2] = 0; break;    // yellow -> green
    case 2: rgb[0] = 0; rgb[1] = 1; rgb[2] = f; break;        // green -> cyan
    default: rgb[0] = 0; rgb[1] = 1 - f; rgb[2] = 1; break;   // cyan -> blue
  }
}

namespace {

vtkSmartPointer<vtkPolyData> meshPolyData(const TriangleMesh& m) {
  vtkNew<vtkPoints> points;
  for (const auto& v : m.vertices) points->InsertNextPoint(v.x(), v.y(), v.z());
  vtkNew<vtkCellArray> cells;
  for (const Face& f : m.faces) {
    const vtkIdType ids[3] = {f[0], f[1], f[2]};
    cells->InsertNextCell(3, ids);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(cells);
  return poly;
}

vtkSmartPointer<vtkActor> meshActor(const TriangleMesh& m, const double rgb[3], double opacity) {
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(meshPolyData(m));
  normals->SetFeatureAngle(60);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(normals->GetOutputPort());
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  actor->GetProperty()->SetOpacity(opacity);
  actor->GetProperty()->SetSpecular(0.2);
  if (opacity < 1) actor->GetProperty()->BackfaceCullingOn();
  return actor;
}

class Scene {
public:
  Scene(const TriangleMesh& surface, const RenderOptions& o) : options_(o) {
    ensureXDisplay();  // a private Xvfb on a server without a display
    renderer_->SetBackground(1, 1, 1);
    window_->SetOffScreenRendering(1);
    window_->SetSize(o.width, o.height);
    window_->AddRenderer(renderer_);
    double b[6] = {1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
    for (const auto& v : surface.vertices)
      for (int d = 0; d < 3; ++d) {
        b[2 * d] = std::min(b[2 * d], v[d]);
        b[2 * d + 1] = std::max(b[2 * d + 1], v[d]);
      }
    for (int k = 0; k < 6; ++k) bounds_[k] = b[k];
    diagonal_ = boundingBoxDiagonal(surface.vertices);
  }
  double diagonal() const { return diagonal_; }
  void add(vtkActor* actor) { renderer_->AddActor(actor); }
  void write(const std::string& path) {
    // The same framing for every picture: the input's bounds, from a fixed direction.
    vtkCamera* cam = renderer_->GetActiveCamera();
    cam->SetFocalPoint(0, 0, 0);
    cam->SetPosition(0, -1, 0);
    cam->SetViewUp(0, 0, 1);
    cam->Azimuth(options_.azimuth_deg);
    cam->Elevation(options_.elevation_deg);
    renderer_->ResetCamera(bounds_);
    cam->Zoom(1.3);
    renderer_->ResetCameraClippingRange();
    window_->Render();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window_);
    grab->ReadFrontBufferOff();
    grab->Update();
    const std::string tmp = path + ".tmp" + std::to_string(::getpid()) + ".png";
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputConnection(grab->GetOutputPort());
    writer->Write();
    if (writer->GetErrorCode() != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
      std::remove(tmp.c_str());
      throw Error(path + ": cannot write the picture");
    }
    renderer_->RemoveAllViewProps();
  }

private:
  RenderOptions options_;
  vtkNew<vtkRenderer> renderer_;
  vtkNew<vtkRenderWindow> window_;
  double bounds_[6];
  double diagonal_ = 1;
};

}  // namespace

std::vector<std::string> renderPictures(const std::string& out_dir, const TriangleMesh& surface,
                                        const SurfaceSkeletonMesh& ms, const pcl::PointCloud<MedialPoint>& medial,
                                        const CurveSkeleton& cs, const RenderOptions& options) {
  Scene scene(surface, options);
  std::vector<std::string> written;
  const double grey[3] = {0.75, 0.75, 0.78}, shell[3] = {0.55, 0.65, 0.85};

  // 1. The surface-skeleton mesh.
  scene.add(meshActor(ms.mesh, grey, 1.0));
  written.push_back(out_dir + "/surface_skeleton.png");
  scene.write(written.back());

  // 2. Medial points by importance.
  {
    vtkNew<vtkPoints> points;
    vtkNew<vtkUnsignedCharArray> colours;
    colours->SetNumberOfComponents(3);
    double max_rho = 0;
    for (const auto& p : medial)
      if (p.isValid()) max_rho = std::max(max_rho, double(p.importance));
    for (const auto& p : medial) {
      if (!p.isValid()) continue;
      points->InsertNextPoint(p.x, p.y, p.z);
      double rgb[3];
      importanceColour(max_rho > 0 ? p.importance / max_rho : 0, rgb);
      const unsigned char c[3] = {static_cast<unsigned char>(255 * rgb[0]), static_cast<unsigned char>(255 * rgb[1]),
                                  static_cast<unsigned char>(255 * rgb[2])};
      colours->InsertNextTypedTuple(c);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(points);
    poly->GetPointData()->SetScalars(colours);
    vtkNew<vtkVertexGlyphFilter> verts;
    verts->SetInputData(poly);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(verts->GetOutputPort());
    mapper->SetColorModeToDirectScalars();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetPointSize(4);
    actor->GetProperty()->SetRenderPointsAsSpheres(true);
    scene.add(actor);
    written.push_back(out_dir + "/medial_points.png");
    scene.write(written.back());
  }

  // 3. Curve skeleton inside the translucent surface.
  {
    scene.add(meshActor(surface, shell, 0.18));
    vtkNew<vtkPoints> points;
    for (const auto& n : cs.nodes) points->InsertNextPoint(n.x(), n.y(), n.z());
    vtkNew<vtkCellArray> lines;
    for (const auto& e : cs.edges) {
      const vtkIdType ids[2] = {e.first, e.second};
      lines->InsertNextCell(2, ids);
    }
    vtkNew<vtkPolyData> graph;
    graph->SetPoints(points);
    graph->SetLines(lines);
    vtkNew<vtkTubeFilter> tubes;
    tubes->SetInputData(graph);
    tubes->SetRadius(0.0035 * scene.diagonal());
    tubes->SetNumberOfSides(12);
    vtkNew<vtkPolyDataMapper> tube_mapper;
    tube_mapper->SetInputConnection(tubes->GetOutputPort());
    vtkNew<vtkActor> tube_actor;
    tube_actor->SetMapper(tube_mapper);
    tube_actor->GetProperty()->SetColor(0.8, 0.1, 0.1);
    scene.add(tube_actor);
    vtkNew<vtkSphereSource> ball;
    ball->SetRadius(0.006 * scene.diagonal());
    ball->SetThetaResolution(12);
    ball->SetPhiResolution(12);
    vtkNew<vtkGlyph3D> balls;
    balls->SetInputData(graph);
    balls->SetSourceConnection(ball->GetOutputPort());
    balls->ScalingOff();
    vtkNew<vtkPolyDataMapper> ball_mapper;
    ball_mapper->SetInputConnection(balls->GetOutputPort());
    ball_mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> ball_actor;
    ball_actor->SetMapper(ball_mapper);
    ball_actor->GetProperty()->SetColor(0.9, 0.35, 0.1);
    scene.add(ball_actor);
    written.push_back(out_dir + "/curve_skeleton.png");
    scene.write(written.back());
  }
  return written;
}

}  // namespace medskel
