// The hierarchical solver's node tree (solver/src/node_tree.h): every patch of the bundled
// scenes (uniform lattices, patches cut at contact lines, triangles) and of hand-built
// rooms with even and odd lattices. The tree must partition each patch's elements level
// by level, and every node a link may sit on must be a convex polygon whose area is its
// elements': the estimator integrates over that outline, so an outline that is not the
// union of the elements would move energy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "node_tree.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rooms.h"

using namespace rad;
using rad::solver::detail::NodeTree;

namespace {

struct TreeStats {
  int inner = 0, inner_linkable = 0, max_depth = 0;
};

// Checks every structural property of t over h; returns counts for class assertions.
TreeStats check_tree(const meshing::Hierarchy& h, const NodeTree& t, const std::string& what) {
  TreeStats st;
  const int n = static_cast<int>(h.elements.size()), np = static_cast<int>(h.patches.size());
  EXPECT_EQ(t.leaves, n) << what;
  EXPECT_GE(static_cast<int>(t.nodes.size()), n + np) << what;
  std::vector<int> seen(static_cast<size_t>(n), 0);
  for (int k = 0; k < static_cast<int>(t.nodes.size()); ++k) {
    const NodeTree::Node& K = t[k];
    if (k < n) {
      ++seen[static_cast<size_t>(k)];
      EXPECT_EQ(t.order[static_cast<size_t>(K.first)], k) << what << " leaf " << k;
      EXPECT_EQ(K.child_count, 0);
      // The parent chain reaches the element's patch root, depth steps of one.
      int d = 0, up = k;
      while (t[up].parent >= 0) {
        EXPECT_EQ(t[t[up].parent].depth + 1, t[up].depth) << what;
        up = t[up].parent;
        ++d;
      }
      EXPECT_EQ(up, t.root(h.elements[static_cast<size_t>(k)].patch)) << what << " leaf " << k;
      EXPECT_EQ(d, K.depth);
      st.max_depth = std::max(st.max_depth, K.depth);
      continue;
    }
    const bool root = k < n + np;
    if (!root) {
      ++st.inner;
      st.inner_linkable += K.linkable ? 1 : 0;
    }
    if (root) {
      EXPECT_TRUE(K.linkable) << what;
    }
    // The children's element ranges partition the node's, in order.
    EXPECT_GT(K.child_count, 0) << what << " node " << k;
    int at = K.first;
    double area = 0;
    for (int c = 0; c < K.child_count; ++c) {
      const int ch = t.children[static_cast<size_t>(K.child_begin + c)];
      EXPECT_EQ(t[ch].parent, k);
      EXPECT_EQ(t[ch].first, at) << what << " node " << k;
      at += t[ch].count;
      area += t[ch].area;
    }
    EXPECT_EQ(at, K.first + K.count) << what;
    EXPECT_NEAR(area, K.area, 1e-12 * K.area) << what;
    for (int i = K.first; i < K.first + K.count; ++i)
      EXPECT_EQ(h.elements[static_cast<size_t>(t.order[static_cast<size_t>(i)])].patch, K.patch) << what;
    if (!K.linkable) continue;
    // A linkable node: a convex planar outline of its elements' area, every element
    // centroid inside it.
    const rad::solver::NodeShape& s = t.shape[static_cast<size_t>(k)];
    EXPECT_GE(s.corners.size(), 3u) << what;
    if (s.corners.size() < 3) continue;
    EXPECT_NEAR(s.area, K.area, 1e-6 * K.area) << what << " node " << k;
    const meshing::Patch& P = h.patches[static_cast<size_t>(K.patch)];
    EXPECT_GT(meshing::dot(s.normal, P.normal), 1 - 1e-9) << what;
    const size_t m = s.corners.size();
    for (size_t c = 0; c < m; ++c) {
      EXPECT_NEAR(meshing::dot(s.corners[c] - P.centroid, P.normal), 0.0, 1e-9 * std::sqrt(P.area)) << what;
      const meshing::Vec3 e0 = s.corners[(c + 1) % m] - s.corners[c], e1 = s.corners[(c + 2) % m] - s.corners[(c + 1) % m];
      EXPECT_GT(meshing::dot(meshing::cross(e0, e1), s.normal), 0.0) << what << " node " << k << " corner " << c;
    }
    for (int i = K.first; i < K.first + K.count; ++i) {
      const meshing::Vec3 x = h.elements[static_cast<size_t>(t.order[static_cast<size_t>(i)])].centroid;
      for (size_t c = 0; c < m; ++c)
        EXPECT_GE(meshing::dot(meshing::cross(s.corners[(c + 1) % m] - s.corners[c], x - s.corners[c]), s.normal),
                  -1e-9 * s.area)
            << what << " node " << k;
    }
    // The elements under its profile points are its own.
    for (int e : t.sample_element[static_cast<size_t>(k)]) {
      if (e < 0) continue;
      bool mine = false;
      for (int i = K.first; i < K.first + K.count && !mine; ++i) mine = t.order[static_cast<size_t>(i)] == e;
      EXPECT_TRUE(mine) << what << " node " << k;
    }
  }
  for (int j = 0; j < n; ++j) EXPECT_EQ(seen[static_cast<size_t>(j)], 1);
  return st;
}

}  // namespace

// Hand-built rooms: lattices of 1..7 elements a side per patch (odd ones split unevenly).
// Uncut lattices split along lattice lines only, so every inner node is linkable and the
// tree is as shallow as halving allows: depth at most ceil(log2(k^2)) + 1.
TEST(NodeTree, LatticePatchesSplitIntoConvexHalves) {
  for (int k : {1, 2, 3, 4, 5, 7}) {
    const rad::test::HandScene hs =
        rad::test::l_room(2 * k, 2, meshing::Rgb{0.5, 0.5, 0.5}, meshing::Rgb{1, 1, 1});
    const NodeTree t = rad::solver::detail::build_node_tree(hs.hierarchy);
    const TreeStats st = check_tree(hs.hierarchy, t, "l_room k=" + std::to_string(k));
    EXPECT_EQ(st.inner, st.inner_linkable) << k;
    EXPECT_LE(st.max_depth, static_cast<int>(std::ceil(std::log2(static_cast<double>(k * k)))) + 1) << k;
    // A binary tree over k^2 leaves has k^2 - 2 inner nodes per patch (none for k = 1).
    EXPECT_EQ(st.inner, static_cast<int>(hs.hierarchy.patches.size()) * std::max(0, k * k - 2)) << k;
  }
}

// The bundled scenes at their settings and at coarser patches: lattices cut at contact
// lines (the Cornell box's blocks on the floor, the office's furniture), triangles, slivers.
TEST(NodeTree, BundledScenesPartitionEveryPatch) {
  for (const char* path : {"/data/cornell_box/cornell_box.toml", "/data/office/office.toml"}) {
    const meshing::Scene scene = meshing::load_scene(std::string(RAD_SOURCE_DIR) + path);
    for (double scale : {1.0, 2.0}) {
      meshing::MeshingOptions o;
      o = meshing::resolve_options(scene, o);
      o.patch_size *= scale;
      const meshing::Hierarchy h = meshing::build_hierarchy(scene, o);
      const NodeTree t = rad::solver::detail::build_node_tree(h);
      const TreeStats st = check_tree(h, t, std::string(path) + " x" + std::to_string(scale));
      // Cut patches may leave a node whose elements are not convex; nearly all are.
      EXPECT_GE(st.inner_linkable, 0.95 * st.inner) << path;
      EXPECT_GT(st.inner, 0) << path;
    }
  }
}
