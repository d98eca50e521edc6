#pragma once
// Exact selection of one order statistic for the Kinect tracker's maps.

#include <algorithm>

namespace trail::tracker {

// The value of rank k (0-based) of a[0, n), the one std::nth_element would
// leave at a + k; a is reordered. Quickselect with branch-free partitions:
// on the maps' few dozen to few hundred values (distances, heights) their
// comparisons are coin flips the branch predictor cannot learn, and
// std::nth_element's branching partitions took most of the maps' time.
// T: float or an unsigned integer key.
template <typename T>
T SelectNth(T* a, int n, int k) {
  int lo = 0, hi = n;  // the rank-k value lies in a[lo, hi)
  while (hi - lo > 24) {
    const T x = a[lo], y = a[lo + (hi - lo) / 2], z = a[hi - 1];
    const T pivot = std::max(std::min(x, y), std::min(std::max(x, y), z));
    // a[lo, less) < pivot <= a[less, hi)
    int less = lo;
    for (int i = lo; i < hi; ++i) {
      const T v = a[i];
      a[i] = a[less];
      a[less] = v;
      less += v < pivot;
    }
    if (k < less) {
      hi = less;
      continue;
    }
    if (less > lo) {
      lo = less;
      continue;
    }
    // Nothing below the pivot: it is the range's least value (two of the
    // three samples were), and its copies are split off instead:
    // a[lo, equal) == pivot < a[equal, hi), never empty.
    int equal = less;
    for (int i = less; i < hi; ++i) {
      const T v = a[i];
      a[i] = a[equal];
      a[equal] = v;
      equal += !(pivot < v);
    }
    if (k < equal) return pivot;
    lo = equal;
  }
  std::nth_element(a + lo, a + k, a + hi);
  return a[k];
}

}  // namespace trail::tracker
