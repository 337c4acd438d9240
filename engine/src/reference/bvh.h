// Private to the CPU reference: a static BVH over axis-aligned boxes (median split on the longest
// centroid axis, up to 4 primitives per leaf). Deterministic: the tree depends only on the boxes.
#pragma once

#include <cstdint>
#include <vector>

namespace lightshafts::reference {

struct BvhBox {
  float lo[3], hi[3];
};

class Bvh {
 public:
  // `boxes[i]` bounds primitive i. The tree keeps a permutation of the primitive indices.
  void build(std::vector<BvhBox> boxes);
  bool empty() const { return nodes_.empty(); }

  // Appends to `out` every primitive whose box meets the segment o + l d, l in [0, lMax]
  // (`invD` = 1/d per component, infinities allowed), in a fixed order.
  void query(const double o[3], const double invD[3], double lMax, std::vector<uint32_t>& out) const;

 private:
  struct Node {
    float lo[3], hi[3];
    uint32_t first;  // inner: index of the left child (right = first + 1); leaf: first in order_
    uint32_t count;  // 0: inner node
  };
  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;
  std::vector<BvhBox> boxes_;  // in order_ order
};

}  // namespace lightshafts::reference
