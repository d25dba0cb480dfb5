// Vertex cycles of faces: the key under which two faces with the same vertices (either
// orientation, any start) compare equal. Shared by the scene readers of this room.
#pragma once

#include <algorithm>
#include <vector>

namespace dmesh::facecycle {

/// Start of the lexicographically smallest rotation of `s`, in O(n) (the two-candidate scan of
/// the minimum cyclic shift; trying every rotation took O(n^2): a face of 30,000 vertices took
/// seconds).
inline size_t smallestRotation(const std::vector<int>& s) {
    const size_t n = s.size();
    size_t i = 0, j = 1, k = 0;
    while (i < n && j < n && k < n) {
        const int a = s[(i + k) % n], b = s[(j + k) % n];
        if (a == b) {
            ++k;
            continue;
        }
        (a > b ? i : j) += k + 1;
        if (i == j) ++j;
        k = 0;
    }
    return std::min(i, j);
}

/// The lexicographically smallest rotation of the cycle in either direction: two faces with
/// the same vertex cycle (either orientation, any start) have the same key.
inline std::vector<int> cycleKey(const std::vector<int>& cycle) {
    const size_t n = cycle.size();
    std::vector<int> best(n), candidate(n);
    const std::vector<int> reversed(cycle.rbegin(), cycle.rend());
    const size_t a = smallestRotation(cycle), b = smallestRotation(reversed);
    for (size_t k = 0; k < n; ++k) {
        best[k] = cycle[(a + k) % n];
        candidate[k] = reversed[(b + k) % n];
    }
    return std::min(best, candidate);
}

}  // namespace dmesh::facecycle
