// Prints the D3Q19 tables of common/lattice.h as OpenCL C #defines. CMake runs it at build time
// and embeds its output ahead of the kernels, so the device never holds a hand copy.
#include <cstdio>

#include "common/lattice.h"

namespace {

template <class Table, class Print>
void print_list(const char* name, const Table& table, Print&& print) {
    std::printf("#define %s {", name);
    for (std::size_t i = 0; i < table.size(); ++i) {
        if (i) std::printf(", ");
        print(table[i]);
    }
    std::printf("}\n");
}

}  // namespace

int main() {
    using namespace lbmtrace::d3q19;
    std::printf("// Generated from common/lattice.h by lattice_defines; do not edit.\n");
    std::printf("#define LATTICE_Q %d\n", q);
    for (int axis = 0; axis < 3; ++axis) {
        const char* names[3] = {"LATTICE_EX", "LATTICE_EY", "LATTICE_EZ"};
        std::printf("#define %s {", names[axis]);
        for (int i = 0; i < q; ++i) std::printf(i ? ", %d" : "%d", e[i][axis]);
        std::printf("}\n");
    }
    print_list("LATTICE_OPPOSITE", opposite, [](int v) { std::printf("%d", v); });
    // The directions that cross each face into the interior, in order: (axis, side) pairs x-, x+,
    // y-, ..., each with the directions whose component along the axis is +1 (low face) or -1
    // (high face); the periodic ghost kernels copy these alone.
    std::printf("#define LATTICE_PULLED {");
    int per_face = -1;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            int count = 0;
            for (int i = 1; i < q; ++i)
                if (e[i][axis] == (side ? -1 : 1)) {
                    std::printf(axis + side + count ? ", %d" : "%d", i);
                    ++count;
                }
            per_face = count;
        }
    std::printf("}\n#define LATTICE_PULLED_PER_FACE %d\n", per_face);
    // Nine significant digits give back the same float; the kernels work in float.
    print_list("LATTICE_W", w, [](double v) { std::printf("%.9ef", v); });
    std::printf("#define LATTICE_CS2 %.9ef\n", cs2);
    return 0;
}
