// Every export format, read back with the format's own reader (VTK's for .vtp) or with a parser
// that follows the format's specification line by line (SWC, CGAL polylines, GraphML).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "medskel/common/curve_skeleton.h"
#include "medskel/common/error.h"
#include "medskel/io/skeleton_export.h"
#include "test_support.h"

using namespace medskel;

namespace {
// A square (0..3) with a chord (0, 2) and a tail 2-4-5: two junctions, a cycle... two cycles.
CurveSkeleton sample() {
  CurveSkeleton s;
  s.nodes = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 1, 0.5}, {3, 1, 0.25}};
  s.radius = {0.1, 0.2, 0.3, 0.4, 0.25, 0.125};
  s.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}, {2, 4}, {4, 5}};
  return s;
}
std::set<std::pair<int, int>> undirected(const std::vector<std::pair<int, int>>& edges) {
  std::set<std::pair<int, int>> out;
  for (auto [a, b] : edges) out.insert({std::min(a, b), std::max(a, b)});
  return out;
}
int nodeAt(const CurveSkeleton& s, const Eigen::Vector3d& p) {
  for (std::size_t i = 0; i < s.nodes.size(); ++i)
    if ((s.nodes[i] - p).norm() == 0) return static_cast<int>(i);
  return -1;
}
PlyData asPly(const CurveSkeleton& s) {
  PlyData ply;
  ply.num_vertices = s.nodes.size();
  for (int d = 0; d < 3; ++d) {
    std::vector<double> c;
    for (const auto& p : s.nodes) c.push_back(p[d]);
    ply.addColumn(std::string(1, "xyz"[d]), PlyData::Type::Float64, c);
  }
  ply.addColumn("radius", PlyData::Type::Float32, s.radius);
  ply.edges = s.edges;
  return ply;
}
}  // namespace

TEST(Export, ShortestNumbersReadBackExactly) {
  EXPECT_EQ(shortestNumber(0.1), "0.1");
  EXPECT_EQ(shortestNumber(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(shortestNumber(3), "3");
  for (double v : {0.1, 1.0 / 3, 6.02214076e23, -1e-300})
    EXPECT_EQ(std::stod(shortestNumber(v)), v);
}

TEST(Export, VtpReadsBackWithVtk) {
  const CurveSkeleton s = sample();
  const std::string path = test::tempDir() + "/g.vtp";
  saveVtp(path, asPly(s), true);
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), 6);
  ASSERT_EQ(poly->GetNumberOfLines(), 7);
  EXPECT_EQ(poly->GetNumberOfPolys(), 0);
  vtkDataArray* radius = poly->GetPointData()->GetArray("radius");
  vtkDataArray* id = poly->GetPointData()->GetArray("node_id");
  ASSERT_NE(radius, nullptr);
  ASSERT_NE(id, nullptr);
  for (vtkIdType i = 0; i < 6; ++i) {
    double p[3];
    poly->GetPoint(i, p);
    EXPECT_EQ(Eigen::Vector3d(p[0], p[1], p[2]), s.nodes[i]);
    EXPECT_EQ(radius->GetTuple1(i), static_cast<float>(s.radius[i]));  // a Float32 column
    EXPECT_EQ(id->GetTuple1(i), i);
  }
  std::vector<std::pair<int, int>> lines;
  auto cells = poly->GetLines();
  cells->InitTraversal();
  vtkIdType n;
  const vtkIdType* pts;
  while (cells->GetNextCell(n, pts)) {
    ASSERT_EQ(n, 2);
    lines.emplace_back(static_cast<int>(pts[0]), static_cast<int>(pts[1]));
  }
  EXPECT_EQ(undirected(lines), undirected(s.edges));
}

// SWC (Cannon et al. 1998; the neuromorpho.org specification): "n T x y z R P" per line, '#'
// comments, n increasing from 1, P = -1 or an earlier n.
TEST(Export, SwcFollowsTheSpecification) {
  const CurveSkeleton s = sample();
  const std::string path = test::tempDir() + "/g.swc";
  const SkeletonForest forest = saveSwc(path, s);
  EXPECT_EQ(forest.cut_edges.size(), 2u);
  std::ifstream in(path);
  std::string line;
  std::map<int, int> node_of_id;
  std::vector<std::pair<int, int>> tree_edges;
  int expected_id = 1, roots = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    int n, type, parent;
    double x, y, z, r;
    ASSERT_TRUE(ls >> n >> type >> x >> y >> z >> r >> parent) << line;
    std::string rest;
    EXPECT_FALSE(ls >> rest) << "extra field in: " << line;
    EXPECT_EQ(n, expected_id++);
    EXPECT_GE(type, 0);
    const int node = nodeAt(s, {x, y, z});
    ASSERT_GE(node, 0) << line;
    EXPECT_EQ(r, s.radius[node]);
    node_of_id[n] = node;
    if (parent == -1) {
      ++roots;
    } else {
      ASSERT_TRUE(parent >= 1 && parent < n) << "parent after child: " << line;
      tree_edges.emplace_back(node_of_id[parent], node);
    }
  }
  EXPECT_EQ(expected_id - 1, 6);
  EXPECT_EQ(roots, 1);
  // Tree edges and the reported cut edges are the graph's edges, each once.
  auto all = tree_edges;
  all.insert(all.end(), forest.cut_edges.begin(), forest.cut_edges.end());
  EXPECT_EQ(all.size(), s.edges.size());
  EXPECT_EQ(undirected(all), undirected(s.edges));
}

// CGAL's polyline format: per line a count n and n points; the branches cover every edge once.
TEST(Export, PolylinesCoverEveryEdgeOnce) {
  const CurveSkeleton s = sample();
  const std::string path = test::tempDir() + "/g.polylines.txt";
  savePolylines(path, s);
  std::ifstream in(path);
  std::string line;
  std::vector<std::pair<int, int>> edges;
  int branches = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    int n;
    ASSERT_TRUE(ls >> n);
    int previous = -1;
    for (int k = 0; k < n; ++k) {
      double x, y, z;
      ASSERT_TRUE(ls >> x >> y >> z);
      const int node = nodeAt(s, {x, y, z});
      ASSERT_GE(node, 0);
      if (previous >= 0) edges.emplace_back(previous, node);
      previous = node;
    }
    ++branches;
  }
  EXPECT_EQ(branches, static_cast<int>(skeletonBranches(s).branches.size()));
  EXPECT_EQ(edges.size(), s.edges.size());
  EXPECT_EQ(undirected(edges), undirected(s.edges));
}

// GraphML: one <node> per node with x y z radius, one <edge> per edge (the file is also checked
// by a strict XML parser, xmllint, in tools_pipeline).
TEST(Export, GraphMlHasEveryNodeAndEdge) {
  const CurveSkeleton s = sample();
  const std::string path = test::tempDir() + "/g.graphml";
  saveGraphMl(path, s);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto count = [&](const std::string& what) {
    int c = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
      ++c;
    return c;
  };
  EXPECT_EQ(count("<node id="), 6);
  EXPECT_EQ(count("<edge source="), 7);
  EXPECT_EQ(count("<data key=\"radius\">"), 6);
  EXPECT_NE(text.find("<edge source=\"n2\" target=\"n4\">"), std::string::npos);
  EXPECT_NE(text.find("<data key=\"z\">0.5</data>"), std::string::npos);
}

TEST(Export, MissingOutputsAndUnknownFormatsAreNamed) {
  const std::string dir = test::tempDir() + "/empty_export";
  std::ofstream(test::tempDir() + "/placeholder");
  ::mkdir(dir.c_str(), 0755);
  try {
    exportOutputs(dir, "swc");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/curve_skeleton.ply"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(exportOutputs(dir, "obj"), Error);
}
