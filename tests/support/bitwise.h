#pragma once
// Bitwise comparison of two runs' fields, for the tests that require the same bits (thread
// counts, the lean plan against --full-pipeline).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace lbmtrace::test {

/// Values of `a` and `b` whose bits differ (a size mismatch counts every value).
template <class V>
std::int64_t differing(const std::vector<V>& a, const std::vector<V>& b) {
    if (a.size() != b.size()) return std::int64_t(std::max(a.size(), b.size()));
    std::int64_t n = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        n += std::memcmp(&a[i], &b[i], sizeof(V)) != 0 ? 1 : 0;
    return n;
}

}  // namespace lbmtrace::test
