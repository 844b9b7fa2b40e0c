#include "gpu/gl/gl_adapter.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <iterator>
#include <limits>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>

// epoxy's own headers: EGL/egl.h and epoxy's khrplatform definitions clash.
#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <fmt/format.h>

#include "common/errors.h"

namespace lbmtrace {

namespace {

std::string egl_error_name(EGLint code) {
    switch (code) {
        case EGL_SUCCESS:
            return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED:
            return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS:
            return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC:
            return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE:
            return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG:
            return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT:
            return "EGL_BAD_CONTEXT";
        case EGL_BAD_DISPLAY:
            return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH:
            return "EGL_BAD_MATCH";
        case EGL_BAD_PARAMETER:
            return "EGL_BAD_PARAMETER";
        case EGL_BAD_SURFACE:
            return "EGL_BAD_SURFACE";
    }
    return fmt::format("EGL error 0x{:x}", code);
}

std::string gl_error_name(GLenum code) {
    switch (code) {
        case GL_INVALID_ENUM:
            return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE:
            return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION:
            return "GL_INVALID_OPERATION";
        case GL_OUT_OF_MEMORY:
            return "GL_OUT_OF_MEMORY";
        case GL_INVALID_FRAMEBUFFER_OPERATION:
            return "GL_INVALID_FRAMEBUFFER_OPERATION";
    }
    return fmt::format("GL error 0x{:x}", code);
}

/// std::runtime_error naming `call` when GL has recorded an error since the last check.
void check_gl(const std::string& call) {
    const GLenum code = glGetError();
    if (code == GL_NO_ERROR) return;
    while (glGetError() != GL_NO_ERROR) {
    }
    throw std::runtime_error(fmt::format("OpenGL: {} failed: {}", call, gl_error_name(code)));
}

std::string gl_string(GLenum name) {
    const auto* text = reinterpret_cast<const char*>(glGetString(name));
    return text ? text : "";
}

struct Candidate {
    std::string name;
    EGLDisplay display = EGL_NO_DISPLAY;
};

std::vector<Candidate> egl_devices(std::vector<std::string>& tried) {
    std::vector<Candidate> out;
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration") ||
        !epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device")) {
        tried.push_back("EGL devices: the EGL client has no EGL_EXT_device_enumeration");
        return out;
    }
    EGLint count = 0;
    if (!eglQueryDevicesEXT(0, nullptr, &count) || count <= 0) {
        tried.push_back(fmt::format("EGL devices: none ({})", egl_error_name(eglGetError())));
        return out;
    }
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
    eglQueryDevicesEXT(count, devices.data(), &count);
    for (EGLint n = 0; n < count; ++n) {
        const char* extensions = eglQueryDeviceStringEXT(devices[std::size_t(n)], EGL_EXTENSIONS);
        const std::string ext = extensions ? extensions : "";
        std::string kind = ext.find("EGL_MESA_device_software") != std::string::npos
                               ? "EGL_MESA_device_software"
                           : ext.find("EGL_EXT_device_drm") != std::string::npos ? "DRM"
                                                                                 : "device";
        out.push_back(
            {fmt::format("EGL device {} ({})", n, kind),
             eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[std::size_t(n)], nullptr)});
    }
    return out;
}

Candidate surfaceless() {
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
        return {"EGL surfaceless (EGL_MESA_platform_surfaceless is not offered)", EGL_NO_DISPLAY};
    }
    return {"EGL surfaceless (EGL_MESA_platform_surfaceless)",
            eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr)};
}

}  // namespace

std::string name_shader_log(const std::string& log, const std::vector<GlSource>& sources) {
    static const std::regex mesa(R"(^0:(\d+)\((\d+)\):)"), nvidia(R"(^0\((\d+)\) ?:)"),
        glslang(R"(^(?:ERROR|WARNING): [^:]*:(\d+):)");
    std::vector<long> first_line;  // of each source in the joined text, 1-based
    long line_number = 1;
    for (const GlSource& source : sources) {
        first_line.push_back(line_number);
        line_number += long(std::count(source.text.begin(), source.text.end(), '\n'));
    }
    std::istringstream in(log);
    std::string line, out;
    while (std::getline(in, line)) {
        std::smatch m;
        const bool glslang_line = std::regex_search(line, m, glslang);
        if (glslang_line || std::regex_search(line, m, mesa) ||
            std::regex_search(line, m, nvidia)) {
            const long joined = std::stol(m[1].str());
            const auto after = std::upper_bound(first_line.begin(), first_line.end(), joined);
            if (after != first_line.begin()) {
                const std::size_t index = std::size_t(after - first_line.begin()) - 1;
                // glslang's "ERROR: " stays in front of the file's name.
                const std::string prefix =
                    glslang_line ? line.substr(0, line.find(':') + 2) : std::string();
                line = fmt::format("{}{}:{}:{}", prefix, sources[index].name,
                                   joined - first_line[index] + 1, m.suffix().str());
            }
        }
        out += line + "\n";
    }
    return out;
}

/// Large storage buffers released by their last GlBuffer, kept for the context's next
/// allocation of the same size. A new buffer costs more than its size suggests on llvmpipe: it
/// mallocs and zeroes the memory, and above glibc's mmap threshold (dynamic, at most 32 MiB)
/// every page is faulted in afresh (a 38 MB mesh buffer took 83 ms on the CI machine kind, 0.46
/// GB/s), so each extraction or frame that allocates what the one before freed would pay that
/// again. Buffers under `smallest` are not kept: malloc mostly serves them from memory already
/// mapped, and reused, the 2.4 MB mesh buffer of a refine-1 extraction at 64^3 made the pass
/// writing its ranges slower (2.6 to 3.0-4.5 ms; not understood). A reused buffer holds what its
/// last user left, which allocate_unset allows; allocate clears it as it clears a new one. The
/// oldest go once more than `limit` bytes are kept.
namespace {

struct BufferPool {
    struct Held {
        std::size_t bytes;
        GLuint name;
    };
    static constexpr std::size_t smallest = std::size_t(4) << 20;
    static constexpr std::size_t limit = std::size_t(256) << 20;
    std::deque<Held> free;  ///< oldest first
    std::size_t free_bytes = 0;

    void release(GLuint name, std::size_t bytes) {
        if (bytes < smallest) {
            glDeleteBuffers(1, &name);
            return;
        }
        free.push_back({bytes, name});
        free_bytes += bytes;
        while (free_bytes > limit) {
            glDeleteBuffers(1, &free.front().name);
            free_bytes -= free.front().bytes;
            free.pop_front();
        }
    }
    /// The newest kept buffer of exactly `bytes`, or 0.
    GLuint take(std::size_t bytes) {
        for (auto it = free.rbegin(); it != free.rend(); ++it) {
            if (it->bytes != bytes) continue;
            const GLuint name = it->name;
            free_bytes -= bytes;
            free.erase(std::next(it).base());
            return name;
        }
        return 0;
    }
    void clear() {
        for (const Held& h : free) glDeleteBuffers(1, &h.name);
        free.clear();
        free_bytes = 0;
    }
};

}  // namespace

struct GlBuffer::Impl {
    GLuint name = 0;
    std::size_t bytes = 0;
    std::weak_ptr<BufferPool> pool;  ///< the context's, while it lives
    ~Impl() {
        if (!name) return;
        if (const std::shared_ptr<BufferPool> p = pool.lock())
            p->release(name, bytes);
        else
            glDeleteBuffers(1, &name);
    }
};

struct GlTexture::Impl {
    GLuint name = 0;
    GLenum format = GL_R32F;
    ~Impl() {
        if (name) glDeleteTextures(1, &name);
    }
};

struct GlProgram::Impl {
    GLuint name = 0;
    ~Impl() {
        if (name) glDeleteProgram(name);
    }
};

struct GlContext::Impl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    GlInfo info;
    std::shared_ptr<BufferPool> pool = std::make_shared<BufferPool>();

    /// Makes a 4.5 (else 4.3) core context current on `candidate`; the reason it could not, or "".
    std::string open(const Candidate& candidate) {
        if (candidate.display == EGL_NO_DISPLAY) return "no display";
        EGLint major = 0, minor = 0;
        if (!eglInitialize(candidate.display, &major, &minor)) {
            return fmt::format("eglInitialize: {}", egl_error_name(eglGetError()));
        }
        for (const char* needed : {"EGL_KHR_create_context", "EGL_KHR_surfaceless_context",
                                   "EGL_KHR_no_config_context"}) {
            if (!epoxy_has_egl_extension(candidate.display, needed)) {
                return fmt::format("EGL {}.{} without {}", major, minor, needed);
            }
        }
        if (!eglBindAPI(EGL_OPENGL_API)) {
            return fmt::format("eglBindAPI(EGL_OPENGL_API): {}", egl_error_name(eglGetError()));
        }
        std::string reason;
        for (const int want_minor : {5, 3}) {
            const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         4,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         want_minor,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
            context =
                eglCreateContext(candidate.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
            if (context != EGL_NO_CONTEXT) break;
            reason = fmt::format("no OpenGL 4.3 core context ({})", egl_error_name(eglGetError()));
        }
        if (context == EGL_NO_CONTEXT) return reason;
        if (!eglMakeCurrent(candidate.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
            reason = fmt::format("eglMakeCurrent: {}", egl_error_name(eglGetError()));
            eglDestroyContext(candidate.display, context);
            context = EGL_NO_CONTEXT;
            return reason;
        }
        display = candidate.display;
        const char* egl_vendor = eglQueryString(display, EGL_VENDOR);
        info.display = candidate.name;
        info.egl_version = fmt::format("{}.{} {}", major, minor, egl_vendor ? egl_vendor : "");
        return "";
    }

    void read_limits() {
        info.vendor = gl_string(GL_VENDOR);
        info.renderer = gl_string(GL_RENDERER);
        info.version = gl_string(GL_VERSION);
        info.glsl_version = gl_string(GL_SHADING_LANGUAGE_VERSION);
        glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &info.max_3d_texture_size);
        GLint64 ssbo = 0;
        glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &ssbo);
        info.max_ssbo_bytes = ssbo;
        for (GLuint a = 0; a < 3; ++a) {
            glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_SIZE, a, &info.max_work_group_size[a]);
            glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, a, &info.max_work_group_count[a]);
        }
        glGetIntegerv(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS, &info.max_work_group_invocations);
        glGetIntegerv(GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS, &info.max_vertex_storage_blocks);
        info.fp64 = epoxy_gl_version() >= 40 || epoxy_has_gl_extension("GL_ARB_gpu_shader_fp64");
        info.int64 = epoxy_has_gl_extension("GL_ARB_gpu_shader_int64");
        check_gl("reading the context's limits");
    }

    ~Impl() {
        if (context == EGL_NO_CONTEXT) return;
        pool->clear();  // while the context is current; buffers still held delete their own
        pool.reset();
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display, context);
        // The display stays initialised: EGL displays are per device and process-wide, and
        // another context of this process may still use it.
    }
};

GlContext::GlContext(const std::string& device_spec) : impl_(std::make_shared<Impl>()) {
    std::string spec = device_spec;
    std::string origin = "--device";
    if (spec.empty()) {
        if (const char* env = std::getenv("LBMTRACE_GL_DEVICE")) {
            spec = env;
            origin = "LBMTRACE_GL_DEVICE";
        }
    }
    std::vector<std::string> tried;
    std::vector<Candidate> candidates;
    if (spec.empty()) {
        candidates = egl_devices(tried);
        candidates.push_back(surfaceless());
    } else if (spec == "surfaceless") {
        candidates.push_back(surfaceless());
    } else {
        char* end = nullptr;
        const long index = std::strtol(spec.c_str(), &end, 10);
        if (end == spec.c_str() || *end != '\0' || index < 0) {
            throw InputError(
                fmt::format("{} '{}': expected an EGL device index (0, 1, ...) or "
                            "'surfaceless'",
                            origin, spec));
        }
        std::vector<Candidate> devices = egl_devices(tried);
        if (std::size_t(index) >= devices.size()) {
            std::string seen;
            for (const Candidate& c : devices) seen += "\n  " + c.name;
            throw InputError(fmt::format("{} {}: no EGL device with that index; {} seen:{}", origin,
                                         spec, devices.size(), seen));
        }
        candidates.push_back(devices[std::size_t(index)]);
    }
    for (const Candidate& candidate : candidates) {
        const std::string reason = impl_->open(candidate);
        if (reason.empty()) {
            impl_->read_limits();
            return;
        }
        tried.push_back(candidate.name + ": " + reason);
    }
    std::string what;
    for (const std::string& t : tried) what += "\n  " + t;
    throw InputError(
        fmt::format("no usable OpenGL 4.3 core context (EGL, headless); tried:{}", what));
}

const GlInfo& GlContext::info() const {
    return impl_->info;
}

namespace {

std::string info_log(GLuint object, bool program) {
    GLint length = 0;
    program ? glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length)
            : glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::string log(std::size_t(std::max(length, 1)), '\0');
    program ? glGetProgramInfoLog(object, length, nullptr, log.data())
            : glGetShaderInfoLog(object, length, nullptr, log.data());
    log.resize(log.find('\0') == std::string::npos ? log.size() : log.find('\0'));
    return log;
}

/// One stage of a program: the header and then its parts, joined into one source string.
struct Stage {
    GLenum type;
    std::string name;
    std::vector<GlSource> sources;  ///< the header first, each ending in a newline
};

Stage make_stage(GLenum type, const std::string& name, const std::string& header,
                 const std::vector<GlSource>& parts) {
    Stage stage{type, name, {{name + " (header)", header}}};
    stage.sources.insert(stage.sources.end(), parts.begin(), parts.end());
    for (GlSource& source : stage.sources) {
        if (!source.text.empty() && source.text.back() != '\n') source.text += '\n';
    }
    return stage;
}

/// Compiles every stage and links them into one program; a failed compile or link throws
/// std::runtime_error with the log rewritten to name the part's file and line.
GLuint build_program(const std::vector<Stage>& stages, const std::string& name) {
    std::vector<GLuint> shaders;
    const auto release = [&] {
        for (const GLuint shader : shaders) glDeleteShader(shader);
    };
    for (const Stage& stage : stages) {
        std::string text;
        for (const GlSource& source : stage.sources) text += source.text;
        const GLchar* pointer = text.data();
        const GLint length = GLint(text.size());
        const GLuint shader = glCreateShader(stage.type);
        shaders.push_back(shader);
        glShaderSource(shader, 1, &pointer, &length);
        glCompileShader(shader);
        GLint ok = GL_FALSE;
        glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            const std::string log = name_shader_log(info_log(shader, false), stage.sources);
            release();
            throw std::runtime_error(
                fmt::format("OpenGL: compiling {} failed:\n{}", stage.name, log));
        }
    }
    const GLuint program = glCreateProgram();
    for (const GLuint shader : shaders) glAttachShader(program, shader);
    glLinkProgram(program);
    release();
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        const std::string log = name_shader_log(info_log(program, true), stages.back().sources);
        glDeleteProgram(program);
        throw std::runtime_error(fmt::format("OpenGL: linking {} failed:\n{}", name, log));
    }
    return program;
}

}  // namespace

GlProgram GlContext::compile(const std::string& name, const std::string& header,
                             const std::vector<GlSource>& parts) {
    const auto start = std::chrono::steady_clock::now();
    const GLuint program =
        build_program({make_stage(GL_COMPUTE_SHADER, name, header, parts)}, name);
    return adopt(program, name, start);
}

GlProgram GlContext::compile_raster(const std::string& name, const std::string& header,
                                    const std::vector<GlSource>& vertex,
                                    const std::vector<GlSource>& fragment) {
    const auto start = std::chrono::steady_clock::now();
    const GLuint program =
        build_program({make_stage(GL_VERTEX_SHADER, vertex.back().name, header, vertex),
                       make_stage(GL_FRAGMENT_SHADER, fragment.back().name, header, fragment)},
                      name);
    return adopt(program, name, start);
}

GlProgram GlContext::adopt(unsigned program_name, const std::string& name,
                           std::chrono::steady_clock::time_point start) {
    GlProgram program;
    program.impl_ = std::make_shared<GlProgram::Impl>();
    program.impl_->name = program_name;
    program.name_ = name;
    check_gl("compiling " + name);
    program.seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return program;
}

void GlContext::draw_ids(const GlProgram& program, std::int64_t vertices, int width, int height,
                         GlBuffer& ids) {
    const std::size_t bytes = std::size_t(width) * std::size_t(height) * sizeof(std::int32_t);
    if (ids.bytes_ < bytes) {
        throw std::logic_error(fmt::format("GlContext::draw_ids: {}x{} ids into a {}-byte buffer",
                                           width, height, ids.bytes_));
    }
    if (vertices > std::numeric_limits<GLsizei>::max()) {
        throw std::runtime_error(fmt::format(
            "OpenGL: {}: {} vertices are more than one draw call takes", program.name_, vertices));
    }
    GLuint framebuffer = 0, renderbuffers[2] = {0, 0}, vertex_array = 0;
    glCreateFramebuffers(1, &framebuffer);
    glCreateRenderbuffers(2, renderbuffers);
    glNamedRenderbufferStorage(renderbuffers[0], GL_R32I, width, height);
    glNamedRenderbufferStorage(renderbuffers[1], GL_DEPTH_COMPONENT32F, width, height);
    glNamedFramebufferRenderbuffer(framebuffer, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                   renderbuffers[0]);
    glNamedFramebufferRenderbuffer(framebuffer, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                   renderbuffers[1]);
    const GLenum status = glCheckNamedFramebufferStatus(framebuffer, GL_FRAMEBUFFER);
    const auto release = [&] {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glDeleteVertexArrays(1, &vertex_array);
        glDeleteRenderbuffers(2, renderbuffers);
        glDeleteFramebuffers(1, &framebuffer);
    };
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        release();
        throw std::runtime_error(fmt::format(
            "OpenGL: {}: an R32I + 32-bit float depth framebuffer of {}x{} is incomplete on {} "
            "(status 0x{:x})",
            program.name_, width, height, impl_->info.renderer, status));
    }
    // Core profiles draw with a vertex array bound; the vertex shader fetches its own positions.
    glCreateVertexArrays(1, &vertex_array);
    glBindVertexArray(vertex_array);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glViewport(0, 0, width, height);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    const GLint none = -1;
    const GLfloat far = 1.0f;
    glClearNamedFramebufferiv(framebuffer, GL_COLOR, 0, &none);
    glClearNamedFramebufferfv(framebuffer, GL_DEPTH, 0, &far);
    glUseProgram(program.impl_->name);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(vertices));
    // The ids, bottom row first, straight into the storage buffer (a pixel pack buffer).
    glNamedFramebufferReadBuffer(framebuffer, GL_COLOR_ATTACHMENT0);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, ids.impl_->name);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, width, height, GL_RED_INTEGER, GL_INT, nullptr);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glMemoryBarrier(GL_ALL_BARRIER_BITS);
    glDisable(GL_DEPTH_TEST);
    release();
    check_gl("drawing " + program.name_);
}

GlBuffer GlContext::allocate(std::size_t bytes, const std::string& what) {
    GlBuffer buffer = allocate_unset(bytes, what);
    const std::uint32_t zero = 0;
    glClearNamedBufferData(buffer.impl_->name, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    check_gl(fmt::format("zeroing {} bytes for {}", buffer.bytes_, what));
    return buffer;
}

GlBuffer GlContext::allocate_unset(std::size_t bytes, const std::string& what) {
    bytes = std::max<std::size_t>(bytes, 4);
    if (std::int64_t(bytes) > impl_->info.max_ssbo_bytes) {
        // The device cannot hold what was asked: refused like a missing device (exit 2).
        throw InputError(
            fmt::format("OpenGL: {} needs {} bytes, more than the {} bytes a storage buffer may "
                        "have on {}; lower the volume's resolution (or --mesh-refine, --spp), or "
                        "use --backend opencl",
                        what, bytes, impl_->info.max_ssbo_bytes, impl_->info.renderer));
    }
    GlBuffer buffer;
    buffer.impl_ = std::make_shared<GlBuffer::Impl>();
    buffer.impl_->bytes = bytes;
    buffer.impl_->pool = impl_->pool;
    buffer.impl_->name = impl_->pool->take(bytes);  // BufferPool
    if (!buffer.impl_->name) {
        glCreateBuffers(1, &buffer.impl_->name);
        glNamedBufferData(buffer.impl_->name, GLsizeiptr(bytes), nullptr, GL_DYNAMIC_COPY);
        check_gl(fmt::format("allocating {} bytes for {}", bytes, what));
    }
    buffer.bytes_ = bytes;
    return buffer;
}

void GlContext::write(GlBuffer& buffer, const void* data, std::size_t bytes, std::size_t offset) {
    if (offset + bytes > buffer.bytes_) {
        throw std::logic_error(fmt::format("GlContext::write: {} bytes at {} into a {}-byte buffer",
                                           bytes, offset, buffer.bytes_));
    }
    glNamedBufferSubData(buffer.impl_->name, GLintptr(offset), GLsizeiptr(bytes), data);
    check_gl("glNamedBufferSubData");
}

void GlContext::read(const GlBuffer& buffer, void* data, std::size_t bytes, std::size_t offset) {
    if (offset + bytes > buffer.bytes_) {
        throw std::logic_error(fmt::format("GlContext::read: {} bytes at {} from a {}-byte buffer",
                                           bytes, offset, buffer.bytes_));
    }
    glGetNamedBufferSubData(buffer.impl_->name, GLintptr(offset), GLsizeiptr(bytes), data);
    check_gl("glGetNamedBufferSubData");
}

void GlContext::bind(const GlBuffer& buffer, int binding) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GLuint(binding), buffer.impl_->name);
    check_gl(fmt::format("binding a storage buffer at {}", binding));
}

GlTexture GlContext::texture_3d(const glm::ivec3& size, const float* values,
                                const std::string& what, int channels) {
    const int limit = impl_->info.max_3d_texture_size;
    if (size.x > limit || size.y > limit || size.z > limit) {
        throw std::runtime_error(fmt::format(
            "OpenGL: {} is {}x{}x{} texels, more than the {} a 3D texture may have along an axis "
            "on {}",
            what, size.x, size.y, size.z, limit, impl_->info.renderer));
    }
    if (channels != 1 && channels != 2) {
        throw std::logic_error(fmt::format("GlContext::texture_3d: {} channels", channels));
    }
    GlTexture texture;
    texture.impl_ = std::make_shared<GlTexture::Impl>();
    glCreateTextures(GL_TEXTURE_3D, 1, &texture.impl_->name);
    const GLuint name = texture.impl_->name;
    texture.impl_->format = channels == 1 ? GL_R32F : GL_RG32F;
    glTextureStorage3D(name, 1, texture.impl_->format, size.x, size.y, size.z);
    glTextureParameteri(name, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(name, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    if (values) {
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        glTextureSubImage3D(name, 0, 0, 0, 0, size.x, size.y, size.z,
                            channels == 1 ? GL_RED : GL_RG, GL_FLOAT, values);
    }
    check_gl(fmt::format("making the {}x{}x{} {} texture of {}", size.x, size.y, size.z,
                         channels == 1 ? "R32F" : "RG32F", what));
    return texture;
}

void GlContext::bind_image(const GlTexture& texture, int unit) {
    glBindImageTexture(GLuint(unit), texture.impl_->name, 0, GL_TRUE, 0, GL_WRITE_ONLY,
                       texture.impl_->format);
    check_gl(fmt::format("binding a texture at image unit {}", unit));
}

void GlContext::bind(const GlTexture& texture, int unit) {
    glBindTextureUnit(GLuint(unit), texture.impl_->name);
    check_gl(fmt::format("binding a texture at unit {}", unit));
}

void GlContext::uniform(const GlProgram& program, int location, std::int32_t value) {
    glProgramUniform1i(program.impl_->name, location, value);
    check_gl(fmt::format("{}: setting uniform {}", program.name_, location));
}

void GlContext::uniform(const GlProgram& program, int location, std::uint32_t value) {
    glProgramUniform1ui(program.impl_->name, location, value);
    check_gl(fmt::format("{}: setting uniform {}", program.name_, location));
}

void GlContext::uniform(const GlProgram& program, int location, std::int64_t value) {
    if (!impl_->info.int64) {
        throw std::runtime_error(
            fmt::format("OpenGL: {} needs GL_ARB_gpu_shader_int64, which {} "
                        "does not offer",
                        program.name_, impl_->info.renderer));
    }
    glProgramUniform1i64ARB(program.impl_->name, location, value);
    check_gl(fmt::format("{}: setting uniform {}", program.name_, location));
}

void GlContext::run(const GlProgram& program, const std::array<unsigned, 3>& groups) {
    for (int a = 0; a < 3; ++a) {
        if (groups[std::size_t(a)] == 0) return;
        if (groups[std::size_t(a)] > unsigned(impl_->info.max_work_group_count[std::size_t(a)])) {
            throw std::runtime_error(
                fmt::format("OpenGL: {}: {} work groups along axis {}, more than {}'s {}",
                            program.name_, groups[std::size_t(a)], a, impl_->info.renderer,
                            impl_->info.max_work_group_count[std::size_t(a)]));
        }
    }
    glUseProgram(program.impl_->name);
    glDispatchCompute(groups[0], groups[1], groups[2]);
    glMemoryBarrier(GL_ALL_BARRIER_BITS);
    check_gl("dispatching " + program.name_);
}

void GlContext::finish() {
    glFinish();
    check_gl("glFinish");
}

}  // namespace lbmtrace
