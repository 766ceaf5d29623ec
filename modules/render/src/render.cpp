#include "medskel/render/render.h"

#include <unistd.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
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
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVertexGlyphFilter.h>
#include <vtkWindowToImageFilter.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/render/x_display.h"

namespace medskel {

void importanceColour(double t, double rgb[3]) {
  t = std::min(1.0, std::max(0.0, t));
  // Blue (0,0,1) -> cyan -> green -> yellow -> red (1,0,0): the hue ramp of the paper's figures.
  const double h = (1.0 - t) * 4.0;  // 4 = blue, 0 = red
  const int seg = std::min(3, static_cast<int>(h));
  const double f = h - seg;
  switch (seg) {
    case 0:
      rgb[0] = 1;
      rgb[1] = f;
      rgb[2] = 0;
      break;  // red -> yellow
    case 1:
      rgb[0] = 1 - f;
      rgb[1] = 1;
      rgb[2] = 0;
      break;  // yellow -> green
    case 2:
      rgb[0] = 0;
      rgb[1] = 1;
      rgb[2] = f;
      break;  // green -> cyan
    default:
      rgb[0] = 0;
      rgb[1] = 1 - f;
      rgb[2] = 1;
      break;  // cyan -> blue
  }
}

ColourRange percentileRange(std::vector<double> values, double low_percent, double high_percent) {
  ColourRange r;
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  if (values.empty()) return r;
  std::sort(values.begin(), values.end());
  auto at = [&](double percent) {
    const double pos = std::min(1.0, std::max(0.0, percent / 100.0)) * (values.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(values.size() - 1, i + 1);
    return values[i] + (pos - i) * (values[j] - values[i]);
  };
  r.low = at(low_percent);
  r.high = at(high_percent);
  if (!(r.high > r.low)) {  // (nearly) constant values: the full range, or a unit one
    r.low = values.front();
    r.high = values.back() > values.front() ? values.back() : values.front() + 1;
  }
  return r;
}

ViewFrame principalViewFrame(const std::vector<Eigen::Vector3d>& points, double azimuth_deg,
                             double elevation_deg) {
  ViewFrame f;
  if (points.empty()) return f;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // eigenvalues ascending
  Eigen::Vector3d axis[3] = {eig.eigenvectors().col(2), eig.eigenvectors().col(1),
                             eig.eigenvectors().col(0)};
  if (!(eig.info() == Eigen::Success) || !axis[0].allFinite() || !axis[1].allFinite()) {
    axis[0] = Eigen::Vector3d::UnitX();
    axis[1] = Eigen::Vector3d::UnitZ();
  }
  // Signs fixed by the data, not by the solver: each axis points where its largest coordinate
  // is positive; the third completes a right-handed frame.
  for (int k = 0; k < 2; ++k) {
    int m = 0;
    axis[k].cwiseAbs().maxCoeff(&m);
    if (axis[k][m] < 0) axis[k] = -axis[k];
  }
  axis[2] = axis[0].cross(axis[1]).normalized();
  // The longest axis runs across the picture, the second up it, the camera looks along the
  // third; then a turn about the up axis and a tilt show the depth.
  const double az = azimuth_deg * kPi / 180.0, el = elevation_deg * kPi / 180.0;
  const Eigen::Vector3d right0 = axis[0], up0 = axis[1], back0 = axis[2];
  const Eigen::Vector3d right = std::cos(az) * right0 - std::sin(az) * back0;
  const Eigen::Vector3d back1 = std::sin(az) * right0 + std::cos(az) * back0;
  f.up = std::cos(el) * up0 - std::sin(el) * back1;
  f.back = (std::sin(el) * up0 + std::cos(el) * back1).normalized();
  f.right = right.normalized();
  f.up = f.back.cross(f.right).normalized();
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - c;
    const double q[3] = {d.dot(f.right), d.dot(f.up), d.dot(f.back)};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], q[k]);
      hi[k] = std::max(hi[k], q[k]);
    }
  }
  f.centre = c + 0.5 * (lo[0] + hi[0]) * f.right + 0.5 * (lo[1] + hi[1]) * f.up +
             0.5 * (lo[2] + hi[2]) * f.back;
  f.width = hi[0] - lo[0];
  f.height = hi[1] - lo[1];
  f.depth = hi[2] - lo[2];
  return f;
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

// A shaded mesh. `smooth`: vertex normals (a closed surface); otherwise flat shading from
// each triangle's own plane, which a skeleton mesh needs: its two sides lie on one sheet, and
// averaged vertex normals there cancel to dark speckles.
vtkSmartPointer<vtkActor> meshActor(vtkPolyData* poly, const double rgb[3], double opacity,
                                    bool scalars, bool smooth = true) {
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkPolyDataNormals> normals;
  if (smooth) {
    normals->SetInputData(poly);
    normals->SetFeatureAngle(60);
    mapper->SetInputConnection(normals->GetOutputPort());
  } else {
    mapper->SetInputData(poly);
  }
  if (scalars)
    mapper->SetColorModeToDirectScalars();
  else
    mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  actor->GetProperty()->SetOpacity(opacity);
  actor->GetProperty()->SetSpecular(0.2);
  if (!smooth) {
    actor->GetProperty()->SetInterpolationToFlat();
    actor->GetProperty()->SetAmbient(0.3);
    actor->GetProperty()->SetDiffuse(0.7);
  }
  if (opacity < 1) actor->GetProperty()->BackfaceCullingOn();
  return actor;
}

vtkSmartPointer<vtkActor> shellActor(const TriangleMesh& surface) {
  const double shell[3] = {0.55, 0.65, 0.85};
  return meshActor(meshPolyData(surface), shell, 0.15, false);
}

vtkSmartPointer<vtkUnsignedCharArray> colours(const std::vector<double>& values,
                                              const ColourRange& range) {
  auto c = vtkSmartPointer<vtkUnsignedCharArray>::New();
  c->SetNumberOfComponents(3);
  for (double v : values) {
    double rgb[3];
    importanceColour((v - range.low) / (range.high - range.low), rgb);
    const unsigned char b[3] = {static_cast<unsigned char>(std::lround(255 * rgb[0])),
                                static_cast<unsigned char>(std::lround(255 * rgb[1])),
                                static_cast<unsigned char>(std::lround(255 * rgb[2]))};
    c->InsertNextTypedTuple(b);
  }
  return c;
}

// The colour legend: the importance ramp with the values at its ends and between.
vtkSmartPointer<vtkScalarBarActor> legend(const ColourRange& range, const std::string& title) {
  vtkNew<vtkLookupTable> table;
  table->SetNumberOfTableValues(256);
  table->SetRange(range.low, range.high);
  for (int i = 0; i < 256; ++i) {
    double rgb[3];
    importanceColour(i / 255.0, rgb);
    table->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  table->Build();
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(table);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%.3g");
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(1.0 - kLegendWidth + 0.01, 0.1);
  bar->SetWidth(kLegendWidth - 0.02);
  bar->SetHeight(0.8);
  bar->SetBarRatio(0.3);
  bar->UnconstrainedFontSizeOn();
  for (vtkTextProperty* t : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
    t->SetColor(0.1, 0.1, 0.1);
    t->SetFontSize(16);
    t->ShadowOff();
    t->BoldOff();
    t->ItalicOff();
  }
  bar->GetTitleTextProperty()->SetFontSize(16);
  return bar;
}

class Scene {
 public:
  Scene(const TriangleMesh& surface, const RenderOptions& o) : options_(o) {
    ensureXDisplay();  // a private Xvfb on a server without a display
    renderer_->SetBackground(1, 1, 1);
    window_->SetOffScreenRendering(1);
    window_->SetSize(o.width, o.height);
    window_->AddRenderer(renderer_);
    frame_ = principalViewFrame(surface.vertices, o.azimuth_deg, o.elevation_deg);
    diagonal_ = boundingBoxDiagonal(surface.vertices);
  }
  double diagonal() const { return diagonal_; }
  /// Half the picture's height in world units: the shape's extent across and up its principal
  /// frame, fitted to the part of the picture left of the legend (when there is one), 8% margin.
  double halfHeight(bool with_legend) const {
    const double aspect = static_cast<double>(options_.width) / options_.height;
    const double usable = with_legend ? 1.0 - kLegendWidth : 1.0;
    return 0.5 * std::max(frame_.height, frame_.width / (aspect * usable)) * 1.08 +
           1e-12 * diagonal_;
  }
  /// World length of one pixel of a picture.
  double pixel(bool with_legend) const { return 2 * halfHeight(with_legend) / options_.height; }
  void add(vtkProp* prop) { renderer_->AddViewProp(prop); }
  void write(const std::string& path, bool with_legend) {
    // The same framing for every picture: the input's principal axes, fitted to the frame (the
    // part left of the legend) with a margin, in parallel projection.
    const double aspect = static_cast<double>(options_.width) / options_.height;
    vtkCamera* cam = renderer_->GetActiveCamera();
    cam->ParallelProjectionOn();
    // The shape's centre sits in the middle of the usable part: shift the focal point right.
    const double half_h = halfHeight(with_legend);
    const double shift = with_legend ? half_h * aspect * kLegendWidth : 0.0;  // world units
    const Eigen::Vector3d focal = frame_.centre + shift * frame_.right;
    const Eigen::Vector3d eye = focal + (frame_.depth + diagonal_ + 1e-12) * frame_.back;
    cam->SetFocalPoint(focal.x(), focal.y(), focal.z());
    cam->SetPosition(eye.x(), eye.y(), eye.z());
    cam->SetViewUp(frame_.up.x(), frame_.up.y(), frame_.up.z());
    cam->SetParallelScale(half_h);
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
  ViewFrame frame_;
  double diagonal_ = 1;
};

}  // namespace

std::vector<std::array<int, 2>> curveLikeEdges(const TriangleMesh& mesh, double thinness) {
  // A triangle whose height is below `thinness` x its longest edge has collapsed onto that edge.
  // Where a vertex's whole fan has (its area below thinness/2 x the sum of the squared longest
  // edges), the mesh is a curve there and drawn as a surface it is a hairline: those edges are
  // drawn as tubes. A lone sliver inside a sheet has non-collapsed neighbours and is left alone.
  const std::size_t n = mesh.vertices.size();
  std::vector<double> fan_area(n, 0.0), fan_scale(n, 0.0);
  std::vector<std::array<int, 2>> thin;
  for (const Face& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    const double l[3] = {(b - c).norm(), (c - a).norm(), (a - b).norm()};
    const int k = l[0] >= l[1] && l[0] >= l[2] ? 0 : l[1] >= l[2] ? 1 : 2;
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (int i = 0; i < 3; ++i) {
      fan_area[f[i]] += area;
      fan_scale[f[i]] += l[k] * l[k];
    }
    if (l[k] > 0 && 2 * area < thinness * l[k] * l[k]) {  // height = 2 area / longest
      int u = f[(k + 1) % 3], v = f[(k + 2) % 3];
      if (u > v) std::swap(u, v);
      thin.push_back({u, v});
    }
  }
  auto collapsed = [&](int v) {
    return fan_scale[v] > 0 && 2 * fan_area[v] < thinness * fan_scale[v];
  };
  std::vector<std::array<int, 2>> edges;
  for (const auto& e : thin)
    if (collapsed(e[0]) && collapsed(e[1])) edges.push_back(e);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

std::vector<std::string> renderPictures(const std::string& out_dir, const TriangleMesh& surface,
                                        const SurfaceSkeletonMesh& ms,
                                        const pcl::PointCloud<MedialPoint>& medial,
                                        const CurveSkeleton& cs, const RenderOptions& options) {
  Scene scene(surface, options);
  std::vector<std::string> written;
  std::vector<double> rho;
  for (const auto& p : medial)
    if (p.isValid()) rho.push_back(p.importance);
  const ColourRange range = percentileRange(rho, options.low_percentile, options.high_percentile);
  const std::string title = "importance";

  // 1. The surface-skeleton mesh coloured by importance, inside the translucent input; its
  //    collapsed, curve-like parts as tubes.
  {
    const std::vector<double> ms_rho(ms.importance.begin(), ms.importance.end());
    auto poly = meshPolyData(ms.mesh);
    poly->GetPointData()->SetScalars(colours(ms_rho, range));
    const double grey[3] = {0.75, 0.75, 0.78};
    scene.add(meshActor(poly, grey, 1.0, true, false));
    const auto edges = curveLikeEdges(ms.mesh, 0.05);
    if (!edges.empty()) {
      vtkNew<vtkCellArray> lines;
      for (const auto& e : edges) {
        const vtkIdType ids[2] = {e[0], e[1]};
        lines->InsertNextCell(2, ids);
      }
      vtkNew<vtkPolyData> curve;
      curve->SetPoints(poly->GetPoints());
      curve->SetLines(lines);
      curve->GetPointData()->SetScalars(poly->GetPointData()->GetScalars());
      vtkNew<vtkPolyDataMapper> mapper;
      mapper->SetInputData(curve);
      mapper->SetColorModeToDirectScalars();
      vtkNew<vtkActor> actor;
      actor->SetMapper(mapper);
      actor->GetProperty()->SetRenderLinesAsTubes(true);
      actor->GetProperty()->SetLineWidth(std::max(3.0, options.height / 110.0));
      scene.add(actor);
    }
    scene.add(shellActor(surface));
    scene.add(legend(range, title));
    written.push_back(out_dir + "/surface_skeleton.png");
    scene.write(written.back(), true);
  }

  // 2. Medial points by importance.
  {
    vtkNew<vtkPoints> points;
    std::vector<double> values;
    for (const auto& p : medial) {
      if (!p.isValid()) continue;
      points->InsertNextPoint(p.x, p.y, p.z);
      values.push_back(p.importance);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(points);
    poly->GetPointData()->SetScalars(colours(values, range));
    vtkNew<vtkVertexGlyphFilter> verts;
    verts->SetInputData(poly);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(verts->GetOutputPort());
    mapper->SetColorModeToDirectScalars();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetPointSize(std::max(4.0, options.height / 180.0));
    actor->GetProperty()->SetRenderPointsAsSpheres(true);
    scene.add(actor);
    scene.add(shellActor(surface));
    scene.add(legend(range, title));
    written.push_back(out_dir + "/medial_points.png");
    scene.write(written.back(), true);
  }

  // 3. Curve skeleton inside the translucent surface.
  {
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
    // Tube and ball sizes in pixels of the picture, so a long thin shape's skeleton shows too.
    const double px = scene.pixel(false);
    vtkNew<vtkTubeFilter> tubes;
    tubes->SetInputData(graph);
    tubes->SetRadius(std::max(2.5 * px, 0.0035 * scene.diagonal()));
    tubes->SetNumberOfSides(12);
    vtkNew<vtkPolyDataMapper> tube_mapper;
    tube_mapper->SetInputConnection(tubes->GetOutputPort());
    vtkNew<vtkActor> tube_actor;
    tube_actor->SetMapper(tube_mapper);
    tube_actor->GetProperty()->SetColor(0.8, 0.1, 0.1);
    scene.add(tube_actor);
    vtkNew<vtkSphereSource> ball;
    ball->SetRadius(std::max(4.5 * px, 0.006 * scene.diagonal()));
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
    scene.add(shellActor(surface));
    written.push_back(out_dir + "/curve_skeleton.png");
    scene.write(written.back(), false);
  }
  return written;
}

}  // namespace medskel
