#include "common/interrupt.h"

#include <csignal>

namespace lbmtrace {

namespace {

volatile std::sig_atomic_t received = 0;
struct sigaction previous_int, previous_term;

extern "C" void record_signal(int signal) {
    received = signal;
}

}  // namespace

InterruptRequests::InterruptRequests() {
    received = 0;
    struct sigaction action = {};
    action.sa_handler = record_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int);
    sigaction(SIGTERM, &action, &previous_term);
}

InterruptRequests::~InterruptRequests() {
    sigaction(SIGINT, &previous_int, nullptr);
    sigaction(SIGTERM, &previous_term, nullptr);
}

int InterruptRequests::signal_received() {
    return received;
}

const char* signal_name(int signal) {
    if (signal == SIGINT) return "SIGINT";
    if (signal == SIGTERM) return "SIGTERM";
    return "a signal";
}

}  // namespace lbmtrace
