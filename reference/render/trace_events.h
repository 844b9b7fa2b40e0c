#pragma once
// The tracer's event sinks (STYLE.md, "Instrument, do not duplicate"). Tracer<T>'s one
// recursion and the liquid intersector's walk take a sink and tell it each step as a ray_log.h
// event. Rendering passes NoRayEvents: its `enabled` is false, every event is built under
// `if constexpr (Events::enabled)`, and the compiler removes it all. `lbmtrace ray` passes a
// BoundedRayLog (common/ray_log.h), which records, so the debugger reads the path the frame
// was rendered with.
#include <utility>

#include "common/ray_log.h"

namespace lbmtrace::render {

/// The sink that hears nothing (rendering, photon tracing).
struct NoRayEvents {
    static constexpr bool enabled = false;
    void push_back(const RayEvent&) {}
};

/// Forwards to `sink`, setting each event's recursion level: the liquid intersector, which
/// the scene query calls, does not know the ray's level.
template <class Sink>
struct LevelledEvents {
    static constexpr bool enabled = Sink::enabled;
    Sink& sink;
    int level;
    void push_back(RayEvent event) {
        event.level = level;
        sink.push_back(std::move(event));
    }
};

}  // namespace lbmtrace::render
