#include "gpu/cl/opencl_adapter.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <stdexcept>

// Error codes are checked explicitly; no other file includes opencl.hpp, so this choice cannot
// clash with a translation unit that enables CL_HPP_ENABLE_EXCEPTIONS.
#include <fmt/format.h>
#include <CL/opencl.hpp>

#include "common/errors.h"

#ifndef CL_PLATFORM_NOT_FOUND_KHR
#define CL_PLATFORM_NOT_FOUND_KHR -1001
#endif

namespace lbmtrace {

std::string opencl_error_name(int code) {
    const char* name = nullptr;
    switch (code) {
#define LBMTRACE_CL_ERROR(symbol) \
    case symbol:                  \
        name = #symbol;           \
        break;
        LBMTRACE_CL_ERROR(CL_SUCCESS)
        LBMTRACE_CL_ERROR(CL_DEVICE_NOT_FOUND)
        LBMTRACE_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
        LBMTRACE_CL_ERROR(CL_COMPILER_NOT_AVAILABLE)
        LBMTRACE_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
        LBMTRACE_CL_ERROR(CL_OUT_OF_RESOURCES)
        LBMTRACE_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
        LBMTRACE_CL_ERROR(CL_PROFILING_INFO_NOT_AVAILABLE)
        LBMTRACE_CL_ERROR(CL_MEM_COPY_OVERLAP)
        LBMTRACE_CL_ERROR(CL_IMAGE_FORMAT_MISMATCH)
        LBMTRACE_CL_ERROR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
        LBMTRACE_CL_ERROR(CL_BUILD_PROGRAM_FAILURE)
        LBMTRACE_CL_ERROR(CL_MAP_FAILURE)
        LBMTRACE_CL_ERROR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
        LBMTRACE_CL_ERROR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
        LBMTRACE_CL_ERROR(CL_COMPILE_PROGRAM_FAILURE)
        LBMTRACE_CL_ERROR(CL_LINKER_NOT_AVAILABLE)
        LBMTRACE_CL_ERROR(CL_LINK_PROGRAM_FAILURE)
        LBMTRACE_CL_ERROR(CL_DEVICE_PARTITION_FAILED)
        LBMTRACE_CL_ERROR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
        LBMTRACE_CL_ERROR(CL_INVALID_VALUE)
        LBMTRACE_CL_ERROR(CL_INVALID_DEVICE_TYPE)
        LBMTRACE_CL_ERROR(CL_INVALID_PLATFORM)
        LBMTRACE_CL_ERROR(CL_INVALID_DEVICE)
        LBMTRACE_CL_ERROR(CL_INVALID_CONTEXT)
        LBMTRACE_CL_ERROR(CL_INVALID_QUEUE_PROPERTIES)
        LBMTRACE_CL_ERROR(CL_INVALID_COMMAND_QUEUE)
        LBMTRACE_CL_ERROR(CL_INVALID_HOST_PTR)
        LBMTRACE_CL_ERROR(CL_INVALID_MEM_OBJECT)
        LBMTRACE_CL_ERROR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
        LBMTRACE_CL_ERROR(CL_INVALID_IMAGE_SIZE)
        LBMTRACE_CL_ERROR(CL_INVALID_SAMPLER)
        LBMTRACE_CL_ERROR(CL_INVALID_BINARY)
        LBMTRACE_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
        LBMTRACE_CL_ERROR(CL_INVALID_PROGRAM)
        LBMTRACE_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
        LBMTRACE_CL_ERROR(CL_INVALID_KERNEL_NAME)
        LBMTRACE_CL_ERROR(CL_INVALID_KERNEL_DEFINITION)
        LBMTRACE_CL_ERROR(CL_INVALID_KERNEL)
        LBMTRACE_CL_ERROR(CL_INVALID_ARG_INDEX)
        LBMTRACE_CL_ERROR(CL_INVALID_ARG_VALUE)
        LBMTRACE_CL_ERROR(CL_INVALID_ARG_SIZE)
        LBMTRACE_CL_ERROR(CL_INVALID_KERNEL_ARGS)
        LBMTRACE_CL_ERROR(CL_INVALID_WORK_DIMENSION)
        LBMTRACE_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE)
        LBMTRACE_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
        LBMTRACE_CL_ERROR(CL_INVALID_GLOBAL_OFFSET)
        LBMTRACE_CL_ERROR(CL_INVALID_EVENT_WAIT_LIST)
        LBMTRACE_CL_ERROR(CL_INVALID_EVENT)
        LBMTRACE_CL_ERROR(CL_INVALID_OPERATION)
        LBMTRACE_CL_ERROR(CL_INVALID_GL_OBJECT)
        LBMTRACE_CL_ERROR(CL_INVALID_BUFFER_SIZE)
        LBMTRACE_CL_ERROR(CL_INVALID_MIP_LEVEL)
        LBMTRACE_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE)
        LBMTRACE_CL_ERROR(CL_INVALID_PROPERTY)
        LBMTRACE_CL_ERROR(CL_INVALID_IMAGE_DESCRIPTOR)
        LBMTRACE_CL_ERROR(CL_INVALID_COMPILER_OPTIONS)
        LBMTRACE_CL_ERROR(CL_INVALID_LINKER_OPTIONS)
        LBMTRACE_CL_ERROR(CL_INVALID_DEVICE_PARTITION_COUNT)
        LBMTRACE_CL_ERROR(CL_PLATFORM_NOT_FOUND_KHR)
#undef LBMTRACE_CL_ERROR
        default:
            name = "unknown OpenCL error";
            break;
    }
    return fmt::format("{} ({})", name, code);
}

namespace {

std::string device_type_name(cl_device_type type) {
    std::string name;
    auto add = [&](cl_device_type bit, const char* text) {
        if (!(type & bit)) return;
        if (!name.empty()) name += '+';
        name += text;
    };
    add(CL_DEVICE_TYPE_CPU, "CPU");
    add(CL_DEVICE_TYPE_GPU, "GPU");
    add(CL_DEVICE_TYPE_ACCELERATOR, "accelerator");
    add(CL_DEVICE_TYPE_CUSTOM, "custom");
    add(CL_DEVICE_TYPE_DEFAULT, "default");
    return name.empty() ? "unknown" : name;
}

void check(cl_int status, const std::string& call) {
    if (status != CL_SUCCESS) {
        throw std::runtime_error(
            fmt::format("OpenCL: {} failed: {}", call, opencl_error_name(status)));
    }
}

}  // namespace

bool ClDeviceInfo::has_extension(const std::string& name) const {
    std::size_t at = 0;
    while ((at = extensions.find(name, at)) != std::string::npos) {
        const std::size_t end = at + name.size();
        const bool starts = at == 0 || extensions[at - 1] == ' ';
        const bool ends = end == extensions.size() || extensions[end] == ' ';
        if (starts && ends) return true;
        at = end;
    }
    return false;
}

std::vector<ClDeviceInfo> list_opencl_devices() {
    std::vector<cl::Platform> platforms;
    const cl_int status = cl::Platform::get(&platforms);
    // No platform: the ICD loader answers CL_PLATFORM_NOT_FOUND_KHR, or it reports zero
    // platforms and opencl.hpp's second clGetPlatformIDs(0, nullptr) call gives
    // CL_INVALID_VALUE. Either is an empty list, not an error.
    if (status == CL_PLATFORM_NOT_FOUND_KHR || (status == CL_INVALID_VALUE && platforms.empty())) {
        return {};
    }
    check(status, "clGetPlatformIDs");

    std::vector<ClDeviceInfo> devices;
    for (std::size_t p = 0; p < platforms.size(); ++p) {
        const cl::Platform& platform = platforms[p];
        cl_int err = CL_SUCCESS;
        const std::string platform_name = platform.getInfo<CL_PLATFORM_NAME>(&err);
        check(err, fmt::format("clGetPlatformInfo(CL_PLATFORM_NAME) on platform {}", p));

        std::vector<cl::Device> platform_devices;
        err = platform.getDevices(CL_DEVICE_TYPE_ALL, &platform_devices);
        if (err == CL_DEVICE_NOT_FOUND) continue;
        check(err, fmt::format("clGetDeviceIDs on platform {} ({})", p, platform_name));

        for (std::size_t d = 0; d < platform_devices.size(); ++d) {
            const cl::Device& device = platform_devices[d];
            const std::string where =
                fmt::format("device {} of platform {} ({})", d, p, platform_name);
            ClDeviceInfo info;
            info.platform_index = int(p);
            info.device_index = int(d);
            info.platform = platform_name;
            info.vendor = device.getInfo<CL_DEVICE_VENDOR>(&err);
            check(err, "clGetDeviceInfo(CL_DEVICE_VENDOR) on " + where);
            info.device = device.getInfo<CL_DEVICE_NAME>(&err);
            check(err, "clGetDeviceInfo(CL_DEVICE_NAME) on " + where);
            info.version = device.getInfo<CL_DEVICE_VERSION>(&err);
            check(err, "clGetDeviceInfo(CL_DEVICE_VERSION) on " + where);
            info.driver_version = device.getInfo<CL_DRIVER_VERSION>(&err);
            check(err, "clGetDeviceInfo(CL_DRIVER_VERSION) on " + where);
            info.type = device_type_name(device.getInfo<CL_DEVICE_TYPE>(&err));
            check(err, "clGetDeviceInfo(CL_DEVICE_TYPE) on " + where);
            info.extensions = device.getInfo<CL_DEVICE_EXTENSIONS>(&err);
            check(err, "clGetDeviceInfo(CL_DEVICE_EXTENSIONS) on " + where);
            info.compute_units = device.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>(&err);
            check(err, "clGetDeviceInfo(CL_DEVICE_MAX_COMPUTE_UNITS) on " + where);
            info.global_memory = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>(&err);
            check(err, "clGetDeviceInfo(CL_DEVICE_GLOBAL_MEM_SIZE) on " + where);
            devices.push_back(std::move(info));
        }
    }
    return devices;
}

namespace {

std::string lower(std::string text) {
    for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

std::string device_list(const std::vector<ClDeviceInfo>& devices) {
    std::string out;
    for (std::size_t i = 0; i < devices.size(); ++i)
        out += fmt::format("{}  {}: {} / {}", i ? "\n" : "", i, devices[i].platform,
                           devices[i].device);
    return out;
}

}  // namespace

ClDeviceInfo choose_opencl_device(const std::string& spec) {
    std::string wanted = spec;
    std::string source = "--device";
    if (wanted.empty()) {
        if (const char* env = std::getenv("LBMTRACE_CL_DEVICE")) {
            wanted = env;
            source = "LBMTRACE_CL_DEVICE";
        }
    }
    const std::vector<ClDeviceInfo> devices = list_opencl_devices();
    if (devices.empty())
        throw InputError(
            "no OpenCL device found: no OpenCL platform (ICD) reports a device; install one "
            "(e.g. pocl-opencl-icd) or use --backend reference");
    if (wanted.empty()) return devices.front();
    const bool is_index = std::all_of(wanted.begin(), wanted.end(),
                                      [](char c) { return std::isdigit((unsigned char)c); });
    if (is_index && wanted.size() < 6) {
        const std::size_t index = std::stoul(wanted);
        if (index < devices.size()) return devices[index];
        throw InputError(fmt::format("{} {}: no OpenCL device with that index; devices seen:\n{}",
                                     source, wanted, device_list(devices)));
    }
    for (const ClDeviceInfo& d : devices)
        if (lower(d.platform + " " + d.device).find(lower(wanted)) != std::string::npos) return d;
    throw InputError(fmt::format(
        "{} '{}': no OpenCL device matches (index or part of the platform or device name); "
        "devices seen:\n{}",
        source, wanted, device_list(devices)));
}

struct ClBuffer::Impl {
    cl::Buffer buffer;
};
struct ClKernel::Impl {
    cl::Kernel kernel;
};
struct ClProgram::Impl {
    cl::Program program;
};
struct ClContext::Impl {
    cl::Device device;
    cl::Context context;
    cl::CommandQueue queue;
};

void ClKernel::set_arg(int index, const ClBuffer& buffer) {
    check(impl_->kernel.setArg(cl_uint(index), buffer.impl_->buffer),
          fmt::format("clSetKernelArg({}, {})", name_, index));
}

void ClKernel::set_arg_bytes(int index, const void* value, std::size_t size) {
    check(impl_->kernel.setArg(cl_uint(index), size, value),
          fmt::format("clSetKernelArg({}, {})", name_, index));
}

ClContext::ClContext(const std::string& device_spec)
    : impl_(std::make_shared<Impl>()), device_(choose_opencl_device(device_spec)) {
    std::vector<cl::Platform> platforms;
    check(cl::Platform::get(&platforms), "clGetPlatformIDs");
    std::vector<cl::Device> devices;
    check(
        platforms.at(std::size_t(device_.platform_index)).getDevices(CL_DEVICE_TYPE_ALL, &devices),
        "clGetDeviceIDs");
    impl_->device = devices.at(std::size_t(device_.device_index));
    cl_int err = CL_SUCCESS;
    impl_->context = cl::Context(impl_->device, nullptr, nullptr, nullptr, &err);
    check(err, "clCreateContext on " + device_.device);
    impl_->queue = cl::CommandQueue(impl_->context, impl_->device, 0, &err);
    check(err, "clCreateCommandQueue on " + device_.device);
}

ClProgram ClContext::build(const std::string& name, const std::string& source,
                           const std::string& options) {
    ClProgram out;
    out.impl_ = std::make_shared<ClProgram::Impl>();
    cl_int err = CL_SUCCESS;
    out.impl_->program = cl::Program(impl_->context, source, false, &err);
    check(err, "clCreateProgramWithSource(" + name + ")");
    const auto start = std::chrono::steady_clock::now();
    err = out.impl_->program.build(std::vector<cl::Device>{impl_->device}, options.c_str());
    out.seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (err != CL_SUCCESS) {
        cl_int log_err = CL_SUCCESS;
        const std::string log =
            out.impl_->program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(impl_->device, &log_err);
        throw std::runtime_error(fmt::format("OpenCL: building {} on {} failed: {}\n{}", name,
                                             device_.device, opencl_error_name(err), log));
    }
    return out;
}

ClKernel ClContext::kernel(const ClProgram& program, const std::string& name) {
    ClKernel out;
    out.impl_ = std::make_shared<ClKernel::Impl>();
    out.name_ = name;
    cl_int err = CL_SUCCESS;
    out.impl_->kernel = cl::Kernel(program.impl_->program, name.c_str(), &err);
    check(err, "clCreateKernel(" + name + ")");
    return out;
}

ClBuffer ClContext::allocate(std::size_t bytes, const std::string& what) {
    ClBuffer out;
    out.impl_ = std::make_shared<ClBuffer::Impl>();
    out.bytes_ = bytes;
    cl_int err = CL_SUCCESS;
    out.impl_->buffer = cl::Buffer(impl_->context, CL_MEM_READ_WRITE,
                                   std::max<std::size_t>(bytes, 4), nullptr, &err);
    check(err, fmt::format("clCreateBuffer({}, {} bytes)", what, bytes));
    const cl_uchar zero = 0;
    check(
        impl_->queue.enqueueFillBuffer(out.impl_->buffer, zero, 0, std::max<std::size_t>(bytes, 4)),
        fmt::format("clEnqueueFillBuffer({})", what));
    return out;
}

void ClContext::write(ClBuffer& buffer, const void* data, std::size_t bytes, std::size_t offset) {
    check(impl_->queue.enqueueWriteBuffer(buffer.impl_->buffer, CL_TRUE, offset, bytes, data),
          "clEnqueueWriteBuffer");
}

void ClContext::read(const ClBuffer& buffer, void* data, std::size_t bytes, std::size_t offset) {
    check(impl_->queue.enqueueReadBuffer(buffer.impl_->buffer, CL_TRUE, offset, bytes, data),
          "clEnqueueReadBuffer");
}

void ClContext::run(const ClKernel& kernel, const std::array<std::size_t, 3>& global,
                    const std::array<std::size_t, 3>& local) {
    const cl::NDRange g(global[0], global[1], global[2]);
    const cl::NDRange l = local[0] == 0 ? cl::NullRange : cl::NDRange(local[0], local[1], local[2]);
    check(impl_->queue.enqueueNDRangeKernel(kernel.impl_->kernel, cl::NullRange, g, l),
          "clEnqueueNDRangeKernel(" + kernel.name() + ")");
}

void ClContext::finish() {
    check(impl_->queue.finish(), "clFinish");
}

}  // namespace lbmtrace
