#pragma once
// Checkpoint files: a run's whole state as named binary sections behind a header that
// identifies what wrote it, with a checksum over every byte, written atomically. A file that is
// truncated, altered or written by another scene, precision, backend or format is refused
// (InputError naming the file, the field and both values), never loaded.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace lbmtrace {

/// Bumped whenever the sections or their meaning change.
/// 2: the reference's lattice.wall_face section is gone (the scene sets it up); 3: so is its
/// lattice.conversion (the marks live in lattice.next_flags within a step, cleared between).
inline constexpr int checkpoint_format_version = 3;

/// What a checkpoint belongs to. A resumed run must match every field but `step`.
struct CheckpointIdentity {
    int format_version = checkpoint_format_version;
    std::string command;       ///< "simulate" or "run" (a run's checkpoint holds its frames too)
    std::string scene_name;    ///< for messages only; the hash decides
    std::string scene_hash;    ///< scene_hash() of the scene as simulated (after --cells)
    std::string precision;     ///< "float" or "double"
    std::string backend;       ///< "reference" or "opencl"
    std::string cells;         ///< "NXxNYxNZ"
    std::string run_settings;  ///< the flags that change the outputs: steps, every, clamp, ...
    std::int64_t step = 0;
};

/// Named binary sections of a checkpoint's payload, in name order.
class CheckpointSections {
  public:
    void put_bytes(const std::string& name, std::string bytes) {
        sections_[name] = std::move(bytes);
    }
    template <class T>
    void put_vector(const std::string& name, const std::vector<T>& values) {
        static_assert(std::is_trivially_copyable_v<T>);
        put_bytes(name, std::string(reinterpret_cast<const char*>(values.data()),
                                    values.size() * sizeof(T)));
    }
    template <class T>
    void put_value(const std::string& name, const T& value) {
        put_vector(name, std::vector<T>{value});
    }

    /// The section's bytes; InputError naming `source` and the section when it is missing.
    const std::string& bytes(const std::string& name) const;
    /// The section as values of T. `expected_count` >= 0: it must hold exactly that many
    /// (InputError naming the section and both counts otherwise).
    template <class T>
    std::vector<T> get_vector(const std::string& name, std::int64_t expected_count = -1) const {
        static_assert(std::is_trivially_copyable_v<T>);
        const std::string& b = bytes(name);
        check_size(name, b.size(), sizeof(T), expected_count);
        std::vector<T> values(b.size() / sizeof(T));
        if (!b.empty()) std::memcpy(values.data(), b.data(), b.size());
        return values;
    }
    template <class T>
    T get_value(const std::string& name) const {
        return get_vector<T>(name, 1)[0];
    }

    const std::map<std::string, std::string>& all() const { return sections_; }
    /// Names the file in errors.
    std::string source;

  private:
    void check_size(const std::string& name, std::size_t bytes, std::size_t element,
                    std::int64_t expected_count) const;
    std::map<std::string, std::string> sections_;
};

struct Checkpoint {
    CheckpointIdentity identity;
    CheckpointSections sections;
};

/// 64-bit FNV-1a of `bytes`, as 16 hex digits (the scene hash and the file checksum).
std::string fnv1a_hex(std::string_view bytes);

/// Writes `checkpoint` to `path` atomically: magic, header, sections, checksum of all of it.
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
/// Reads and verifies a checkpoint; a short, altered or unreadable file is InputError naming
/// the file and what failed (the stored and computed checksum, the byte offset).
Checkpoint read_checkpoint(const std::filesystem::path& path);
/// InputError naming `path`, the first field of `stored` that differs from `expected` (all
/// but step) and both values.
void check_identity(const std::filesystem::path& path, const CheckpointIdentity& stored,
                    const CheckpointIdentity& expected);

/// The checkpoint of step `step` in folder `dir`: dir/step_NNNNNNNNN.ckpt.
std::filesystem::path checkpoint_path(const std::filesystem::path& dir, std::int64_t step);
/// The checkpoint files in `dir`, newest (highest step) first.
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& dir);
/// Removes all but the `keep` newest checkpoints of `dir`.
void prune_checkpoints(const std::filesystem::path& dir, int keep);

}  // namespace lbmtrace
