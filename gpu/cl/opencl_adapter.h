#pragma once
// The one OpenCL adapter (OpenCL 1.2 through CL/opencl.hpp). OpenCL headers stay in its .cpp
// files, so the rest of the code never sees a cl_ type.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lbmtrace {

/// One OpenCL device as the ICD loader reports it.
struct ClDeviceInfo {
    int platform_index = 0, device_index = 0;
    std::string platform;        ///< platform name, e.g. "Portable Computing Language"
    std::string vendor;          ///< device vendor
    std::string device;          ///< device name
    std::string version;         ///< CL_DEVICE_VERSION, e.g. "OpenCL 1.2 pocl 3.1"
    std::string driver_version;  ///< CL_DRIVER_VERSION
    std::string type;            ///< "CPU", "GPU", "accelerator", ... joined by '+'
    unsigned compute_units = 0;
    std::uint64_t global_memory = 0;  ///< bytes
    std::string extensions;           ///< CL_DEVICE_EXTENSIONS, space-separated

    /// Whether the device offers `name` (e.g. "cl_khr_gl_sharing") among its extensions.
    bool has_extension(const std::string& name) const;
};

/// Every device of every platform. No platform (no ICD installed) or a platform without devices
/// gives an empty list, not an error; any other OpenCL failure throws std::runtime_error naming
/// the call and the error code.
std::vector<ClDeviceInfo> list_opencl_devices();

/// The symbolic name of an OpenCL error code, e.g. "CL_OUT_OF_RESOURCES (-5)".
std::string opencl_error_name(int code);

/// The device that `spec` names: an index into list_opencl_devices(), or a case-insensitive
/// substring of "platform device"; empty: $LBMTRACE_CL_DEVICE, else the first device. No device
/// or no match throws InputError naming what was looked for and what exists.
ClDeviceInfo choose_opencl_device(const std::string& spec);

class ClContext;

/// A device buffer (owned jointly by its copies).
class ClBuffer {
  public:
    ClBuffer() = default;
    std::size_t bytes() const { return bytes_; }
    explicit operator bool() const { return bool(impl_); }

  private:
    friend class ClContext;
    friend class ClKernel;
    struct Impl;
    std::shared_ptr<Impl> impl_;
    std::size_t bytes_ = 0;
};

/// One kernel of a built program; arguments are set by index.
class ClKernel {
  public:
    ClKernel() = default;
    void set_arg(int index, const ClBuffer& buffer);
    template <class V>
    void set_arg(int index, const V& value) {
        set_arg_bytes(index, &value, sizeof(V));
    }
    const std::string& name() const { return name_; }

  private:
    friend class ClContext;
    void set_arg_bytes(int index, const void* value, std::size_t size);
    struct Impl;
    std::shared_ptr<Impl> impl_;
    std::string name_;
};

/// A built program; `seconds` is how long the OpenCL compiler took.
class ClProgram {
  public:
    ClProgram() = default;
    double build_seconds() const { return seconds_; }

  private:
    friend class ClContext;
    struct Impl;
    std::shared_ptr<Impl> impl_;
    double seconds_ = 0;
};

/// One device with its context and one in-order queue.
class ClContext {
  public:
    /// Opens the device choose_opencl_device(spec) names.
    explicit ClContext(const std::string& device_spec);
    const ClDeviceInfo& device() const { return device_; }

    /// Builds `source` (`name` appears in errors); a failed build throws std::runtime_error
    /// carrying the compiler's log.
    ClProgram build(const std::string& name, const std::string& source,
                    const std::string& options = "-cl-std=CL1.2");
    ClKernel kernel(const ClProgram& program, const std::string& name);
    /// A buffer of `bytes`, zeroed; `what` names it in errors.
    ClBuffer allocate(std::size_t bytes, const std::string& what);
    void write(ClBuffer& buffer, const void* data, std::size_t bytes, std::size_t offset = 0);
    void read(const ClBuffer& buffer, void* data, std::size_t bytes, std::size_t offset = 0);
    /// Enqueues `kernel` over `global` work-items in groups of `local` (0 in local[0]: the
    /// implementation's choice).
    void run(const ClKernel& kernel, const std::array<std::size_t, 3>& global,
             const std::array<std::size_t, 3>& local);
    /// Waits for everything enqueued.
    void finish();

  private:
    struct Impl;
    std::shared_ptr<Impl> impl_;
    ClDeviceInfo device_;
};

}  // namespace lbmtrace
