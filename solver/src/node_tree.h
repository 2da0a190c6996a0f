#pragma once
// Internal: the hierarchical solver's node tree (issue 13). Every patch is the root of a
// binary tree whose leaves are its elements; an inner node is the union of the elements
// on one side of a lattice line through its parent (an element edge that no element of
// the parent straddles), so every node of a convex patch is convex, its outline the
// convex hull of its elements' corners, and links can sit at any level on either side.
// Node ids: [0, elements) the leaves (node j is element j), [elements, elements +
// patches) the roots (node elements + p is patch p), then the inner nodes, each patch's
// contiguous and in preorder (a parent before its children).
#include <array>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/solver/pair_estimator.h"

namespace rad::solver::detail {

using meshing::Rgb;

struct NodeTree {
  struct Node {
    int parent = -1;
    int child_begin = 0, child_count = 0;  // into `children`
    int first = 0, count = 0;              // the elements order[first, first + count)
    int patch = 0;
    int depth = 0;                         // 0 at the root
    double area = 0;                       // sum of its elements' areas
    /// Its outline is a convex polygon of at most 32 corners whose area is its elements'
    /// (links may sit on it). Leaves and roots always are; an inner node whose elements
    /// do not make a convex polygon (no straddle-free line: its children are then all
    /// its elements) never carries a link.
    bool linkable = true;
  };
  int leaves = 0;
  std::vector<Node> nodes;
  std::vector<int> children;
  std::vector<int> order;            // element ids, every node's contiguous
  std::vector<NodeShape> shape;      // per linkable node (empty corners otherwise)
  /// Per node, the element under each of its profile_points (pair_estimator.h), -1 past
  /// their count: where a shooter's B is sampled against its kernel profile.
  std::vector<std::array<int, kProfileCorners + 1>> sample_element;
  std::vector<int> inner_begin;      // per patch: its first inner node id
  std::vector<int> inner_count;      // per patch: how many inner nodes

  int root(int patch) const { return leaves + patch; }
  /// Every node's area-weighted mean of x (one value per element; leaves: x itself).
  std::vector<Rgb> means(const std::vector<Rgb>& x) const;
  bool is_leaf(int k) const { return k < leaves; }
  const Node& operator[](int k) const { return nodes[static_cast<size_t>(k)]; }
  /// The patch's nodes as 0..size-1 (root 0, inner nodes, then leaves), for per-patch
  /// work arrays.
  int local_size(int patch, const meshing::Hierarchy& h) const;
  int local(int k, const meshing::Hierarchy& h) const;
};

/// The tree of every patch of `h`.
NodeTree build_node_tree(const meshing::Hierarchy& h);

/// The linkable nodes a link on node k splits into: its children, a child that is not
/// linkable replaced by its own (recursively). Empty for a leaf.
void linkable_children(const NodeTree& t, int k, std::vector<int>& out);

}  // namespace rad::solver::detail
