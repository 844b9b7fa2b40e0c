// libFuzzer target: a snapshot or a user's VDB file, through the readers the command line
// uses, which run OpenVDB in a forked child (common/child_process.h). README.md here says why
// the target fuzzes that path and not OpenVDB's reader in this process.
//
// The child inherits the sanitizers and libFuzzer's handlers. Left alone, a child that dies
// would write a crash file of its own while this process, which sees only an InputError, goes
// on. So in the child, after fork:
//  - fatal signals take their default action: a child that OpenVDB's own heap overrun kills
//    dies by the signal, and the reader's contract (an InputError naming the file) is checked
//    here, in the parent;
//  - a sanitizer report ends the child through our death callback, which marks a shared page
//    when the report is in this executable's code (lbmtrace's, and the OpenVDB templates it
//    instantiates) rather than in Debian's uninstrumented libraries (libopenvdb, or libstdc++
//    called by it); the parent then aborts, and libFuzzer keeps the input as a crash;
//  - the child is killed when this process exits (a timeout here must not leave it running).
#include <dlfcn.h>
#include <link.h>
#include <pthread.h>
#include <sanitizer/asan_interface.h>
#include <sanitizer/common_interface_defs.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "common/errors.h"
#include "tests/fuzz/fuzz_inputs.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

/// Shared between this process and its children: set by a child whose sanitizer report lies in
/// our code.
struct ChildReport {
    volatile int ours;
    char description[256];
};
ChildReport* child_report = nullptr;

/// Whether `pc` lies in this executable's own code: not in a shared library, and not in one of
/// the symbols the executable exports, which are the sanitizers' runtime and interceptors (our
/// code is not exported).
bool in_our_code(const void* pc, bool* in_runtime = nullptr) {
    Dl_info where{}, self{};
    void* entry = nullptr;  // the ElfW(Sym) of the exported symbol found, if any
    if (!dladdr1(pc, &where, &entry, RTLD_DL_SYMENT) ||
        !dladdr(reinterpret_cast<const void*>(&child_report), &self) || !where.dli_fname ||
        !self.dli_fname || std::strcmp(where.dli_fname, self.dli_fname) != 0)
        return false;
    const auto address = reinterpret_cast<std::uintptr_t>(pc);
    const auto start = reinterpret_cast<std::uintptr_t>(where.dli_saddr);
    const auto* symbol = static_cast<const ElfW(Sym)*>(entry);
    const bool exported =
        symbol && where.dli_saddr && address >= start && address < start + symbol->st_size;
    if (in_runtime) *in_runtime = exported;
    return !exported;
}

void child_death() {
    // UBSan reports come only from instrumented code, which is ours. An ASan report found by an
    // interceptor (memcpy, say) is the caller's: one frame up, which the runtime's frame pointer
    // gives. A report without a program counter (a bad free, say) follows heap damage that
    // OpenVDB's reader did.
    bool ours = true;
    const char* what = "undefined behaviour";
    if (__asan_report_present()) {
        const void* pc = reinterpret_cast<const void*>(__asan_get_report_pc());
        bool in_runtime = false;
        ours = pc != nullptr && in_our_code(pc, &in_runtime);
        if (in_runtime) {
            const auto* frame = static_cast<void* const*>(__asan_get_report_bp());
            ours = frame != nullptr && in_our_code(frame[1]);
        }
        what = __asan_get_report_description();
    }
    if (ours) {
        std::snprintf(child_report->description, sizeof child_report->description, "%s", what);
        child_report->ours = 1;
    }
}

void after_fork_in_child() {
    for (const int signal : {SIGSEGV, SIGBUS, SIGABRT, SIGILL, SIGFPE})
        std::signal(signal, SIG_DFL);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    __sanitizer_set_death_callback(child_death);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    void* page = ::mmap(nullptr, sizeof(ChildReport), PROT_READ | PROT_WRITE,
                        MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (page == MAP_FAILED) {
        std::perror("mmap");
        std::abort();
    }
    child_report = static_cast<ChildReport*>(page);
    ::pthread_atfork(nullptr, nullptr, after_fork_in_child);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    child_report->ours = 0;
    try {
        lbmtrace::fuzz::read_vdb_input(lbmtrace::fuzz::input_file(data, size, ".vdb"));
    } catch (const lbmtrace::InputError&) {
        // The expected answer to a corrupt file, a child's death included.
    }
    if (child_report->ours) {
        std::fprintf(stderr,
                     "vdb_fuzz: a reader's child process had a sanitizer report in lbmtrace's "
                     "code (%s; its report is above)\n",
                     child_report->description);
        std::abort();
    }
    return 0;
}
