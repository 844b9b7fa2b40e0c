#include "reference/render/embree_adapter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <type_traits>

// Embree 4: include <embree4/rtcore.h> instead; the query wrappers below hold the rest.
#include <embree3/rtcore.h>
#include <fmt/format.h>

namespace lbmtrace {

// ---- The device ------------------------------------------------------------------------------

namespace {

const char* error_name(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE:
            return "RTC_ERROR_NONE";
        case RTC_ERROR_UNKNOWN:
            return "RTC_ERROR_UNKNOWN";
        case RTC_ERROR_INVALID_ARGUMENT:
            return "RTC_ERROR_INVALID_ARGUMENT";
        case RTC_ERROR_INVALID_OPERATION:
            return "RTC_ERROR_INVALID_OPERATION";
        case RTC_ERROR_OUT_OF_MEMORY:
            return "RTC_ERROR_OUT_OF_MEMORY";
        case RTC_ERROR_UNSUPPORTED_CPU:
            return "RTC_ERROR_UNSUPPORTED_CPU";
        case RTC_ERROR_CANCELLED:
            return "RTC_ERROR_CANCELLED";
    }
    return "unknown Embree error code";
}

}  // namespace

struct EmbreeDevice::State {
    RTCDevice device = nullptr;
    mutable std::mutex mutex;
    mutable std::string first_error;
    mutable int error_count = 0;

    // Embree may call this from any of its threads.
    static void on_error(void* user, RTCError code, const char* message) {
        auto* state = static_cast<State*>(user);
        std::lock_guard lock(state->mutex);
        if (state->error_count++ == 0) {
            state->first_error = fmt::format("{}: {}", error_name(code), message ? message : "");
        }
    }
};

EmbreeDevice::EmbreeDevice(const std::string& config) : state_(std::make_unique<State>()) {
    state_->device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
    if (!state_->device) {
        const RTCError code = rtcGetDeviceError(nullptr);
        throw EmbreeError(fmt::format("cannot create an Embree device (config \"{}\"): {}", config,
                                      error_name(code)));
    }
    rtcSetDeviceErrorFunction(state_->device, &State::on_error, state_.get());
}

EmbreeDevice::~EmbreeDevice() {
    if (state_ && state_->device) rtcReleaseDevice(state_->device);
}

EmbreeDevice::EmbreeDevice(EmbreeDevice&&) noexcept = default;

EmbreeDevice& EmbreeDevice::operator=(EmbreeDevice&& other) noexcept {
    if (this != &other) {
        if (state_ && state_->device) rtcReleaseDevice(state_->device);
        state_ = std::move(other.state_);
    }
    return *this;
}

RTCDeviceTy* EmbreeDevice::handle() const {
    return state_ ? state_->device : nullptr;
}

std::string EmbreeDevice::pending_error() const {
    if (!state_) return "";
    std::lock_guard lock(state_->mutex);
    return state_->first_error;
}

void EmbreeDevice::check(const std::string& what) const {
    if (!state_) throw EmbreeError(fmt::format("{}: the Embree device was moved from", what));
    std::string message;
    int count = 0;
    {
        std::lock_guard lock(state_->mutex);
        count = state_->error_count;
        message = std::move(state_->first_error);
        state_->first_error.clear();
        state_->error_count = 0;
    }
    if (count == 0) return;
    if (count > 1) message += fmt::format(" (and {} more error(s))", count - 1);
    throw EmbreeError(fmt::format("{}: Embree reported {}", what, message));
}

std::string embree_version() {
    // No "threads=" here: with TBB, Embree turns that into a process-wide tbb::global_control.
    const EmbreeDevice device;
    const auto version = rtcGetDeviceProperty(device.handle(), RTC_DEVICE_PROPERTY_VERSION);
    return fmt::format("{}.{}.{}", version / 10000, version / 100 % 100, version % 100);
}

// ---- The scene -------------------------------------------------------------------------------

namespace {

// ---- Embree 3 / Embree 4: the one place they differ ----------------------------------------
// Embree 3.13 (Debian): rtcIntersect1(scene, RTCIntersectContext*, rayhit), and callbacks see
// that context. Embree 4: rtcIntersect1(scene, rayhit, RTCIntersectArguments*) whose `context`
// is an RTCRayQueryContext*, which the callbacks then see. Either way the scene's per-query data
// rides in a struct that starts with the context, so a callback casts the context back to it.
#if RTC_VERSION_MAJOR >= 4
using QueryContext = RTCRayQueryContext;
void init_query_context(QueryContext* context) {
    rtcInitRayQueryContext(context);
}
void intersect1(RTCScene scene, QueryContext* context, RTCRayHit* rayhit) {
    RTCIntersectArguments arguments;
    rtcInitIntersectArguments(&arguments);
    arguments.context = context;
    rtcIntersect1(scene, rayhit, &arguments);
}
void occluded1(RTCScene scene, QueryContext* context, RTCRay* ray) {
    RTCOccludedArguments arguments;
    rtcInitOccludedArguments(&arguments);
    arguments.context = context;
    rtcOccluded1(scene, ray, &arguments);
}
#else
using QueryContext = RTCIntersectContext;
void init_query_context(QueryContext* context) {
    rtcInitIntersectContext(context);
}
void intersect1(RTCScene scene, QueryContext* context, RTCRayHit* rayhit) {
    rtcIntersect1(scene, context, rayhit);
}
void occluded1(RTCScene scene, QueryContext* context, RTCRay* ray) {
    rtcOccluded1(scene, context, ray);
}
#endif
// ----------------------------------------------------------------------------------------------

// Attaches an indexed triangle geometry (xyz floats, three indices per triangle) to `scene`;
// returns its geometry id.
unsigned attach_triangle_buffers(RTCDevice device, RTCScene scene, const float* xyz,
                                 std::size_t vertex_count, const unsigned* indices,
                                 std::size_t triangle_count) {
    RTCGeometry mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertex_data = static_cast<float*>(rtcSetNewGeometryBuffer(
        mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count));
    auto* index_data = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangle_count));
    if (vertex_data && index_data) {
        std::copy(xyz, xyz + 3 * vertex_count, vertex_data);
        std::copy(indices, indices + 3 * triangle_count, index_data);
    }
    rtcCommitGeometry(mesh);
    const unsigned id = rtcAttachGeometry(scene, mesh);
    rtcReleaseGeometry(mesh);
    return id;
}

/// One query's data, seen by the liquid callbacks. `context` must stay the first member.
struct Query {
    QueryContext context;
    const SceneRay* ray = nullptr;
    const LiquidIntersector* liquid = nullptr;
    LiquidShadow shadow = LiquidShadow::transparent;
    bool with_liquid_hit = false;
    LiquidHit liquid_hit;  ///< the last hit handed to Embree, in double
};
// The callbacks' cast from the context back to its Query is valid for a standard-layout struct.
static_assert(std::is_standard_layout_v<Query>);

Query* query_of(QueryContext* context) {
    return reinterpret_cast<Query*>(context);
}

// The liquid's hit for a ray that Embree has shortened to `embree_t_far` (a nearer surface found
// already), or nullopt.
std::optional<LiquidHit> liquid_hit_before(const Query& query, float embree_t_far) {
    if (!query.liquid || !*query.liquid) return std::nullopt;
    const SceneRay& ray = *query.ray;
    const double t_far = std::min(ray.t_max, static_cast<double>(embree_t_far));
    if (!(t_far >= ray.t_min)) return std::nullopt;
    std::optional<LiquidHit> hit = (*query.liquid)(ray.origin, ray.direction, ray.t_min, t_far);
    if (hit && !(hit->t >= ray.t_min && hit->t <= t_far)) return std::nullopt;
    return hit;
}

float round_down(double x) {
    const auto f = static_cast<float>(x);
    return static_cast<double>(f) <= x ? f : std::nextafter(f, -std::numeric_limits<float>::max());
}
float round_up(double x) {
    const auto f = static_cast<float>(x);
    return static_cast<double>(f) >= x ? f : std::nextafter(f, std::numeric_limits<float>::max());
}

// Box triangles: face f (axis f / 2, at the box's min for even f, max for odd f) is triangles
// 2f and 2f + 1, so primID / 12 is the box and primID % 12 / 2 the face. Corner n of a box is
// (n & 1, (n >> 1) & 1, (n >> 2) & 1) between min and max.
constexpr int triangles_per_box = 12;

std::array<std::array<unsigned, 3>, triangles_per_box> box_triangles() {
    std::array<std::array<unsigned, 3>, triangles_per_box> triangles{};
    for (int face = 0; face < 6; ++face) {
        const int axis = face / 2, side = face % 2;
        const int b = (axis + 1) % 3, c = (axis + 2) % 3;
        std::array<unsigned, 4> quad{};
        const int corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int q = 0; q < 4; ++q) {
            quad[q] =
                static_cast<unsigned>((side << axis) | (corners[q][0] << b) | (corners[q][1] << c));
        }
        triangles[2 * face] = {quad[0], quad[1], quad[2]};
        triangles[2 * face + 1] = {quad[0], quad[2], quad[3]};
    }
    return triangles;
}

void check_geometry(const SceneGeometry& geometry, bool with_liquid_callback) {
    if (geometry.floor) {
        const FloorQuad& floor = *geometry.floor;
        if (!(floor.max.x > floor.min.x && floor.max.y > floor.min.y)) {
            throw std::invalid_argument(fmt::format(
                "Embree scene: floor quad [{}, {}] x [{}, {}] is empty (need max > min)",
                floor.min.x, floor.max.x, floor.min.y, floor.max.y));
        }
    }
    for (std::size_t i = 0; i < geometry.boxes.size(); ++i) {
        const SceneBox& box = geometry.boxes[i];
        if (!(box.max.x > box.min.x && box.max.y > box.min.y && box.max.z > box.min.z)) {
            throw std::invalid_argument(fmt::format(
                "Embree scene: box {} (id {}) from [{}, {}, {}] to [{}, {}, {}] is empty (need "
                "max > min)",
                i, box.id, box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z));
        }
    }
    if (geometry.liquid_box) {
        const auto& [lo, hi] = *geometry.liquid_box;
        if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z)) {
            throw std::invalid_argument(
                fmt::format("Embree scene: liquid box from [{}, {}, {}] to [{}, {}, {}] is empty",
                            lo.x, lo.y, lo.z, hi.x, hi.y, hi.z));
        }
        if (!with_liquid_callback) {
            throw std::invalid_argument("Embree scene: a liquid box needs a liquid callback");
        }
    }
}

}  // namespace

struct EmbreeScene::State {
    const EmbreeDevice* device = nullptr;
    RTCScene scene = nullptr;
    SceneGeometry geometry;
    LiquidIntersector liquid;
    unsigned floor_id = RTC_INVALID_GEOMETRY_ID;
    unsigned boxes_id = RTC_INVALID_GEOMETRY_ID;
    unsigned liquid_id = RTC_INVALID_GEOMETRY_ID;

    ~State() {
        if (scene) rtcReleaseScene(scene);
    }

    // Embree calls these with geometryUserPtr = this State.
    static void liquid_bounds(const RTCBoundsFunctionArguments* args) {
        const auto* state = static_cast<const State*>(args->geometryUserPtr);
        const auto& [lo, hi] = *state->geometry.liquid_box;
        RTCBounds* bounds = args->bounds_o;
        bounds->lower_x = round_down(lo.x);
        bounds->lower_y = round_down(lo.y);
        bounds->lower_z = round_down(lo.z);
        bounds->upper_x = round_up(hi.x);
        bounds->upper_y = round_up(hi.y);
        bounds->upper_z = round_up(hi.z);
    }

    static void liquid_intersect(const RTCIntersectFunctionNArguments* args) {
        if (args->N != 1 || !args->valid[0]) return;  // only rtcIntersect1 is used
        Query* query = query_of(args->context);
        auto* rayhit = reinterpret_cast<RTCRayHit*>(args->rayhit);
        const std::optional<LiquidHit> hit = liquid_hit_before(*query, rayhit->ray.tfar);
        if (!hit) return;
        rayhit->ray.tfar = static_cast<float>(hit->t);
        rayhit->hit.Ng_x = static_cast<float>(hit->normal.x);
        rayhit->hit.Ng_y = static_cast<float>(hit->normal.y);
        rayhit->hit.Ng_z = static_cast<float>(hit->normal.z);
        rayhit->hit.u = 0.0f;
        rayhit->hit.v = 0.0f;
        rayhit->hit.primID = args->primID;
        rayhit->hit.geomID = args->geomID;
        rayhit->hit.instID[0] = args->context->instID[0];
        query->liquid_hit = *hit;
        query->with_liquid_hit = true;
    }

    static void liquid_occluded(const RTCOccludedFunctionNArguments* args) {
        if (args->N != 1 || !args->valid[0]) return;  // only rtcOccluded1 is used
        Query* query = query_of(args->context);
        if (query->shadow != LiquidShadow::opaque) return;
        auto* ray = reinterpret_cast<RTCRay*>(args->ray);
        if (liquid_hit_before(*query, ray->tfar)) {
            ray->tfar = -std::numeric_limits<float>::infinity();  // Embree's "occluded"
        }
    }

    unsigned attach_triangles(const std::vector<std::array<float, 3>>& vertices,
                              const std::vector<std::array<unsigned, 3>>& triangles) {
        return attach_triangle_buffers(device->handle(), scene, vertices.data()->data(),
                                       vertices.size(), triangles.data()->data(), triangles.size());
    }

    void build() {
        scene = rtcNewScene(device->handle());
        device->check("creating the Embree scene");
        // Robust traversal: rays through shared triangle edges (box corners, the board's
        // diagonal) must not slip through.
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);

        if (geometry.floor) {
            const FloorQuad& floor = *geometry.floor;
            const auto y = static_cast<float>(floor.height);
            const auto x0 = static_cast<float>(floor.min.x), x1 = static_cast<float>(floor.max.x);
            const auto z0 = static_cast<float>(floor.min.y), z1 = static_cast<float>(floor.max.y);
            floor_id = attach_triangles({{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}},
                                        {{0, 1, 2}, {0, 2, 3}});
        }
        if (!geometry.boxes.empty()) {
            std::vector<std::array<float, 3>> vertices;
            std::vector<std::array<unsigned, 3>> triangles;
            const auto one_box = box_triangles();
            for (const SceneBox& box : geometry.boxes) {
                const auto first = static_cast<unsigned>(vertices.size());
                for (int n = 0; n < 8; ++n) {
                    vertices.push_back({static_cast<float>((n & 1) ? box.max.x : box.min.x),
                                        static_cast<float>((n & 2) ? box.max.y : box.min.y),
                                        static_cast<float>((n & 4) ? box.max.z : box.min.z)});
                }
                for (const auto& triangle : one_box) {
                    triangles.push_back(
                        {first + triangle[0], first + triangle[1], first + triangle[2]});
                }
            }
            boxes_id = attach_triangles(vertices, triangles);
        }
        if (geometry.liquid_box) {
            RTCGeometry user = rtcNewGeometry(device->handle(), RTC_GEOMETRY_TYPE_USER);
            rtcSetGeometryUserPrimitiveCount(user, 1);
            rtcSetGeometryUserData(user, this);
            rtcSetGeometryBoundsFunction(user, &State::liquid_bounds, this);
            rtcSetGeometryIntersectFunction(user, &State::liquid_intersect);
            rtcSetGeometryOccludedFunction(user, &State::liquid_occluded);
            rtcCommitGeometry(user);
            liquid_id = rtcAttachGeometry(scene, user);
            rtcReleaseGeometry(user);
        }
        rtcCommitScene(scene);
        device->check("building the Embree scene");
    }

    static RTCRay embree_ray(const SceneRay& ray, double t_max) {
        RTCRay r{};
        r.org_x = static_cast<float>(ray.origin.x);
        r.org_y = static_cast<float>(ray.origin.y);
        r.org_z = static_cast<float>(ray.origin.z);
        r.dir_x = static_cast<float>(ray.direction.x);
        r.dir_y = static_cast<float>(ray.direction.y);
        r.dir_z = static_cast<float>(ray.direction.z);
        r.tnear = static_cast<float>(std::max(ray.t_min, 0.0));
        r.tfar = static_cast<float>(t_max);
        r.time = 0.0f;
        r.mask = 0xFFFFFFFFu;
        r.id = 0;
        r.flags = 0;
        return r;
    }

    // A planar hit at t on the plane coordinate[axis] = plane, t recomputed in double from the
    // plane (Embree's float t only chose the surface).
    static void planar_hit(const SceneRay& ray, int axis, double plane, float embree_t, Hit& hit) {
        const double d = ray.direction[axis];
        double t = d != 0.0 ? (plane - ray.origin[axis]) / d : static_cast<double>(embree_t);
        t = std::clamp(t, ray.t_min, ray.t_max);
        hit.t = t;
        hit.position = ray.at(t);
        hit.position[axis] = plane;
        hit.normal = glm::dvec3(0.0);
        hit.normal[axis] = d > 0.0 ? -1.0 : 1.0;
    }

    Hit intersect(const SceneRay& ray, const LiquidIntersector& liquid_callback) const {
        Query query;
        init_query_context(&query.context);
        query.ray = &ray;
        query.liquid = &liquid_callback;
        RTCRayHit rayhit{};
        rayhit.ray = embree_ray(ray, ray.t_max);
        rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        intersect1(scene, &query.context, &rayhit);

        Hit hit;
        const unsigned id = rayhit.hit.geomID;
        if (id == RTC_INVALID_GEOMETRY_ID) return hit;
        if (id == floor_id) {
            hit.kind = HitKind::floor;
            planar_hit(ray, 1, geometry.floor->height, rayhit.ray.tfar, hit);
        } else if (id == boxes_id) {
            const unsigned box_index = rayhit.hit.primID / triangles_per_box;
            const int face = static_cast<int>(rayhit.hit.primID % triangles_per_box) / 2;
            const SceneBox& box = geometry.boxes[box_index];
            const int axis = face / 2;
            hit.kind = HitKind::box;
            hit.box_id = box.id;
            hit.color_index = box.color_index;
            planar_hit(ray, axis, face % 2 ? box.max[axis] : box.min[axis], rayhit.ray.tfar, hit);
        } else if (id == liquid_id && query.with_liquid_hit) {
            hit.kind = HitKind::liquid;
            hit.t = query.liquid_hit.t;
            hit.position = ray.at(hit.t);
            hit.normal = query.liquid_hit.normal;
            hit.starts_inside = query.liquid_hit.starts_inside;
        }
        return hit;
    }

    bool occluded(const SceneRay& ray, double t_max, LiquidShadow shadow) const {
        const double t_stop = std::min(t_max, ray.t_max);
        if (!(t_stop >= ray.t_min)) return false;
        SceneRay shadow_ray = ray;
        shadow_ray.t_max = t_stop;
        Query query;
        init_query_context(&query.context);
        query.ray = &shadow_ray;
        query.liquid = &liquid;
        query.shadow = shadow;
        RTCRay r = embree_ray(shadow_ray, t_stop);
        occluded1(scene, &query.context, &r);
        return r.tfar == -std::numeric_limits<float>::infinity();
    }
};

SceneGeometry scene_geometry(const RenderSettings& settings) {
    SceneGeometry geometry;
    const Chessboard& board = settings.chessboard;
    geometry.floor = FloorQuad{board.origin.y,
                               {board.origin.x, board.origin.z},
                               {board.origin.x + board.extent.x, board.origin.z + board.extent.y}};
    for (std::size_t i = 0; i < settings.boxes.size(); ++i) {
        const Box& box = settings.boxes[i];
        geometry.boxes.push_back({box.min, box.max, static_cast<int>(i), static_cast<int>(i)});
    }
    const VolumePlacement& volume = settings.volume;
    if (volume.cells.x > 0 && volume.cells.y > 0 && volume.cells.z > 0) {
        geometry.liquid_box = std::pair{volume.box_min(), volume.box_max()};
    }
    return geometry;
}

EmbreeScene::EmbreeScene(const EmbreeDevice& device, const SceneGeometry& geometry,
                         LiquidIntersector liquid)
    : state_(std::make_unique<State>()) {
    check_geometry(geometry, static_cast<bool>(liquid));
    state_->device = &device;
    state_->geometry = geometry;
    state_->liquid = std::move(liquid);
    state_->build();
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

Hit EmbreeScene::intersect(const SceneRay& ray) const {
    return state_->intersect(ray, state_->liquid);
}

Hit EmbreeScene::intersect(const SceneRay& ray, const LiquidIntersector& liquid) const {
    return state_->intersect(ray, liquid);
}

bool EmbreeScene::occluded(const SceneRay& ray, double t_max, LiquidShadow liquid) const {
    return state_->occluded(ray, t_max, liquid);
}

const SceneGeometry& EmbreeScene::geometry() const {
    return state_->geometry;
}

struct EmbreeMeshScene::State {
    const EmbreeDevice* device = nullptr;
    RTCScene scene = nullptr;
    std::size_t triangles = 0;

    ~State() {
        if (scene) rtcReleaseScene(scene);
    }
};

EmbreeMeshScene::EmbreeMeshScene(const EmbreeDevice& device,
                                 const std::vector<glm::vec3>& positions,
                                 const std::vector<glm::uvec3>& triangles)
    : state_(std::make_unique<State>()) {
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float) &&
                  sizeof(glm::uvec3) == 3 * sizeof(unsigned));
    for (const glm::uvec3& triangle : triangles) {
        for (int c = 0; c < 3; ++c) {
            if (triangle[c] >= positions.size()) {
                throw std::invalid_argument(fmt::format(
                    "mesh triangle index {} past its {} vertices", triangle[c], positions.size()));
            }
        }
    }
    state_->device = &device;
    state_->triangles = triangles.size();
    state_->scene = rtcNewScene(device.handle());
    device.check("creating the Embree mesh scene");
    rtcSetSceneFlags(state_->scene, RTC_SCENE_FLAG_ROBUST);  // a closed mesh: no leaks at edges
    if (!triangles.empty()) {
        attach_triangle_buffers(device.handle(), state_->scene, &positions.data()->x,
                                positions.size(), &triangles.data()->x, triangles.size());
    }
    rtcCommitScene(state_->scene);
    device.check("building the Embree mesh scene");
}

EmbreeMeshScene::~EmbreeMeshScene() = default;
EmbreeMeshScene::EmbreeMeshScene(EmbreeMeshScene&&) noexcept = default;
EmbreeMeshScene& EmbreeMeshScene::operator=(EmbreeMeshScene&&) noexcept = default;

std::optional<MeshHit> EmbreeMeshScene::intersect(const SceneRay& ray) const {
    if (state_->triangles == 0 || !(ray.t_max >= ray.t_min)) return std::nullopt;
    QueryContext context;
    init_query_context(&context);
    RTCRayHit rayhit{};
    rayhit.ray.org_x = static_cast<float>(ray.origin.x);
    rayhit.ray.org_y = static_cast<float>(ray.origin.y);
    rayhit.ray.org_z = static_cast<float>(ray.origin.z);
    rayhit.ray.dir_x = static_cast<float>(ray.direction.x);
    rayhit.ray.dir_y = static_cast<float>(ray.direction.y);
    rayhit.ray.dir_z = static_cast<float>(ray.direction.z);
    rayhit.ray.tnear = static_cast<float>(std::max(ray.t_min, 0.0));
    rayhit.ray.tfar = static_cast<float>(ray.t_max);
    rayhit.ray.mask = 0xFFFFFFFFu;
    rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    intersect1(state_->scene, &context, &rayhit);
    if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return MeshHit{static_cast<double>(rayhit.ray.tfar), rayhit.hit.primID,
                   static_cast<double>(rayhit.hit.u), static_cast<double>(rayhit.hit.v)};
}

}  // namespace lbmtrace
