#pragma once
// The one EGL/GL adapter: a headless OpenGL 4.5 core context (4.3 at least: compute shaders and
// SSBOs) on an EGL device or Mesa's surfaceless platform, no window and no X server, with the
// functions loaded by libepoxy. EGL and GL headers stay in its .cpp file, so the rest of the code
// never sees a GL type.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace lbmtrace {

/// What the context is and the limits the GL stages depend on.
struct GlInfo {
    std::string display;      ///< how it was made, e.g. "EGL device 0 (EGL_MESA_device_software)"
    std::string egl_version;  ///< "1.5 Mesa Project"
    std::string vendor, renderer, version, glsl_version;  ///< glGetString's answers
    int max_3d_texture_size = 0;
    std::int64_t max_ssbo_bytes = 0;  ///< GL_MAX_SHADER_STORAGE_BLOCK_SIZE
    std::array<int, 3> max_work_group_size{};
    std::array<int, 3> max_work_group_count{};
    int max_work_group_invocations = 0;
    int max_vertex_storage_blocks = 0;  ///< GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS (may be 0)
    bool fp64 = false;                  ///< GL_ARB_gpu_shader_fp64 (core since 4.0)
    bool int64 = false;                 ///< GL_ARB_gpu_shader_int64
};

/// One file of a shader program, named in compile errors.
struct GlSource {
    std::string name;  ///< e.g. "gpu/gl/shaders/min_max.comp"
    std::string text;
};

class GlContext;

/// A shader storage buffer (owned jointly by its copies).
class GlBuffer {
  public:
    GlBuffer() = default;
    std::size_t bytes() const { return bytes_; }
    explicit operator bool() const { return bool(impl_); }

  private:
    friend class GlContext;
    struct Impl;
    std::shared_ptr<Impl> impl_;
    std::size_t bytes_ = 0;
};

/// A 3D texture of one or two float channels (R32F, RG32F), read with texelFetch (no
/// filtering), written by compute shaders as an image.
class GlTexture {
  public:
    GlTexture() = default;
    explicit operator bool() const { return bool(impl_); }

  private:
    friend class GlContext;
    struct Impl;
    std::shared_ptr<Impl> impl_;
};

/// A linked program (compute, or the raster pipeline's vertex and fragment shaders); `seconds` is
/// how long the driver took to compile and link it.
class GlProgram {
  public:
    GlProgram() = default;
    double build_seconds() const { return seconds_; }
    const std::string& name() const { return name_; }

  private:
    friend class GlContext;
    struct Impl;
    std::shared_ptr<Impl> impl_;
    double seconds_ = 0;
    std::string name_;
};

/// Work groups of `size` invocations that cover `items` (a dispatch's count along one axis).
inline unsigned groups_for(std::int64_t items, int size) {
    return unsigned((items + size - 1) / size);
}

/// One headless context, current on the thread that made it (use it from that thread only).
class GlContext {
  public:
    /// `device_spec`: "surfaceless", an EGL device index, or empty: $LBMTRACE_GL_DEVICE, else the
    /// EGL devices in order and then the surfaceless platform, the first that gives a 4.3+ core
    /// context. None: InputError listing every display tried and why it failed.
    explicit GlContext(const std::string& device_spec);
    const GlInfo& info() const;

    /// Compiles and links one compute shader: `header` (the `#version` line, extensions and
    /// defines) and then `parts`, joined into one source string (drivers number lines across
    /// strings differently; Mesa ignores `#line`'s source number), so that the driver's
    /// messages, rewritten to name the part's file and line, say where an error is. A failed
    /// compile or link throws std::runtime_error carrying the rewritten log.
    GlProgram compile(const std::string& name, const std::string& header,
                      const std::vector<GlSource>& parts);
    /// The raster pipeline: a vertex and a fragment shader, each `header` and then its parts (the
    /// stage's own file last, which names it), compiled and linked as compile() does.
    GlProgram compile_raster(const std::string& name, const std::string& header,
                             const std::vector<GlSource>& vertex,
                             const std::vector<GlSource>& fragment);
    /// Draws `vertices` vertices of the raster `program` as triangles, without vertex attributes
    /// (the vertex shader fetches what it needs by gl_VertexID), both faces, into a width x
    /// height R32I image cleared to -1 behind a 32-bit float depth test (the nearest fragment
    /// wins); then copies the image, bottom row first, into `ids` (width x height ints).
    void draw_ids(const GlProgram& program, std::int64_t vertices, int width, int height,
                  GlBuffer& ids);
    /// A storage buffer of `bytes` (at least 4), zeroed; `what` names it in errors.
    GlBuffer allocate(std::size_t bytes, const std::string& what);
    /// The same, its contents left undefined: for a buffer whose every element a shader or a
    /// write() sets before anything reads it. llvmpipe zeroes at about 0.5 GB/s (a refine-4
    /// pyramid of 64^3 cells: 170 ms of clearing beside 160 ms of shaders). A buffer of the same
    /// size that this context released is reused, as it is (gl_adapter.cpp, BufferPool): llvmpipe
    /// zeroes a new one anyway, faulting its pages in at that rate.
    GlBuffer allocate_unset(std::size_t bytes, const std::string& what);
    void write(GlBuffer& buffer, const void* data, std::size_t bytes, std::size_t offset = 0);
    void read(const GlBuffer& buffer, void* data, std::size_t bytes, std::size_t offset = 0);
    /// Binds `buffer` to the SSBO binding point `binding` for the runs that follow.
    void bind(const GlBuffer& buffer, int binding);
    /// A size.x x size.y x size.z 3D texture of `channels` floats a texel (1: R32F, 2: RG32F)
    /// holding `values` (x fastest, channels interleaved; null: undefined until a shader writes
    /// it); `what` names it in errors. std::runtime_error past GL_MAX_3D_TEXTURE_SIZE.
    GlTexture texture_3d(const glm::ivec3& size, const float* values, const std::string& what,
                         int channels = 1);
    /// Binds `texture` to image unit `unit` for a shader to write (an image3D with
    /// layout(binding = unit) and the texture's format).
    void bind_image(const GlTexture& texture, int unit);
    /// Binds `texture` to texture unit `unit` (a sampler3D with layout(binding = unit)).
    void bind(const GlTexture& texture, int unit);
    void uniform(const GlProgram& program, int location, std::int32_t value);
    void uniform(const GlProgram& program, int location, std::uint32_t value);
    void uniform(const GlProgram& program, int location, std::int64_t value);
    /// Dispatches `groups` work groups of `program` and orders its writes before later reads.
    void run(const GlProgram& program, const std::array<unsigned, 3>& groups);
    /// Waits for everything dispatched.
    void finish();

  private:
    static GlProgram adopt(unsigned program_name, const std::string& name,
                           std::chrono::steady_clock::time_point start);
    struct Impl;
    std::shared_ptr<Impl> impl_;
};

/// Rewrites a driver's compile log for a source that is `sources` joined in order (each ending
/// in a newline): Mesa's "0:L(C): error", NVIDIA's "0(L) : error" and glslangValidator's
/// "ERROR: 0:L: ..." (or "ERROR: FILE:L: ..."), L a line of the joined text, become "file:l: error"
/// ("ERROR: file:l: ...") with l the line within the source that holds it. Other lines are left as
/// they are.
std::string name_shader_log(const std::string& log, const std::vector<GlSource>& sources);

}  // namespace lbmtrace
