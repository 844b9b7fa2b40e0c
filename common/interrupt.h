#pragma once
// SIGINT and SIGTERM as a request to stop: the handler only records the signal, and the time-step
// loop stops after the step it is in (writing a last checkpoint when checkpointing is on).
namespace lbmtrace {

/// Installs the SIGINT and SIGTERM handlers while it lives; restores the previous ones after.
class InterruptRequests {
  public:
    InterruptRequests();
    ~InterruptRequests();
    InterruptRequests(const InterruptRequests&) = delete;
    InterruptRequests& operator=(const InterruptRequests&) = delete;

    /// The signal that asked to stop (SIGINT or SIGTERM), or 0.
    static int signal_received();
};

/// "SIGINT", "SIGTERM" or "signal N".
const char* signal_name(int signal);

}  // namespace lbmtrace
