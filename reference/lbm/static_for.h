#pragma once
// Compile-time unrolled loops: the lattice directions become constants, so the inner kernels
// have no loops left and vectorise along x.
#include <type_traits>
#include <utility>

namespace lbmtrace::lbm {

template <class Body, int... I>
[[gnu::always_inline]] inline void unroll(Body&& body, std::integer_sequence<int, I...>) {
    (body(std::integral_constant<int, I>{}), ...);
}

/// Put after the parameters of a lambda given to static_for: its call operator is always
/// inlined. GCC 12 leaves a body out of line once a unit grows (the Smagorinsky tensor's in
/// collide, when stream_collide.cpp gained its wall-and-interface run), and a call in the loop
/// stops the loop from vectorising (the drop_splash sweep then ran 1.35x slower).
#define LBMTRACE_UNROLLED __attribute__((always_inline))

/// Calls body(std::integral_constant<int, i>{}) for i = 0 .. n-1.
template <int n, class Body>
[[gnu::always_inline]] inline void static_for(Body&& body) {
    unroll(body, std::make_integer_sequence<int, n>{});
}

}  // namespace lbmtrace::lbm
