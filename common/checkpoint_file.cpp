#include "common/checkpoint_file.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/errors.h"

namespace lbmtrace {

namespace fs = std::filesystem;

namespace {

// Layout: magic, u64 header size, header JSON, u64 section count, per section u64 name size,
// name, u64 size, bytes; then the u64 FNV-1a of every byte before it. Little-endian, as the
// machines that run lbmtrace are.
constexpr char magic[8] = {'L', 'B', 'M', 'C', 'K', 'P', 'T', '\n'};

/// FNV-1a 64 of `bytes`, going on from `hash` (the offset basis for a fresh one).
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ull) {
    for (const char c : bytes) {
        hash ^= std::uint8_t(c);
        hash *= 0x100000001b3ull;
    }
    return hash;
}

nlohmann::json identity_json(const CheckpointIdentity& id) {
    return {{"format_version", id.format_version},
            {"command", id.command},
            {"scene_name", id.scene_name},
            {"scene_hash", id.scene_hash},
            {"precision", id.precision},
            {"backend", id.backend},
            {"cells", id.cells},
            {"run_settings", id.run_settings},
            {"step", id.step}};
}

/// Reads the file's blocks in order, each bounds-checked against what is left before the
/// checksum.
class Cursor {
  public:
    Cursor(const fs::path& path, std::string_view data) : path_(path), data_(data) {}
    std::uint64_t u64(const char* what) {
        need(sizeof(std::uint64_t), what);
        std::uint64_t value;
        std::memcpy(&value, data_.data() + at_, sizeof value);
        at_ += sizeof value;
        return value;
    }
    std::string_view block(const char* what) {
        const std::uint64_t size = u64(what);
        need(size, what);
        const std::string_view out = data_.substr(at_, size);
        at_ += size;
        return out;
    }
    bool done() const { return at_ == data_.size(); }
    std::size_t at() const { return at_; }

  private:
    void need(std::uint64_t bytes, const char* what) const {
        if (bytes > data_.size() - at_)
            throw InputError(fmt::format(
                "checkpoint {}: {} at byte {} needs {} bytes, {} are left (a damaged file)",
                path_.string(), what, at_, bytes, data_.size() - at_));
    }
    const fs::path& path_;
    std::string_view data_;
    std::size_t at_ = 0;
};

}  // namespace

std::string fnv1a_hex(std::string_view bytes) {
    return fmt::format("{:016x}", fnv1a(bytes));
}

const std::string& CheckpointSections::bytes(const std::string& name) const {
    const auto it = sections_.find(name);
    if (it == sections_.end())
        throw InputError(fmt::format("checkpoint {}: section '{}' is missing (format {})", source,
                                     name, checkpoint_format_version));
    return it->second;
}

void CheckpointSections::check_size(const std::string& name, std::size_t bytes, std::size_t element,
                                    std::int64_t expected_count) const {
    if (bytes % element != 0 ||
        (expected_count >= 0 && bytes != std::size_t(expected_count) * element))
        throw InputError(fmt::format(
            "checkpoint {}: section '{}' holds {} bytes, this run expects {} values of {} bytes",
            source, name, bytes, expected_count >= 0 ? std::to_string(expected_count) : "whole",
            element));
}

void write_checkpoint(const fs::path& path, const Checkpoint& checkpoint) {
    // Streamed, with the checksum kept on the way: no second copy of the state in memory.
    write_atomically(path, [&](const fs::path& temporary) {
        std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
        std::uint64_t hash = fnv1a({});
        const auto put = [&](std::string_view bytes) {
            hash = fnv1a(bytes, hash);
            stream.write(bytes.data(), std::streamsize(bytes.size()));
        };
        const auto put_u64 = [&](std::uint64_t value) {
            put({reinterpret_cast<const char*>(&value), sizeof value});
        };
        const auto put_block = [&](std::string_view bytes) {
            put_u64(bytes.size());
            put(bytes);
        };
        put({magic, sizeof magic});
        put_block(identity_json(checkpoint.identity).dump());
        put_u64(checkpoint.sections.all().size());
        for (const auto& [name, bytes] : checkpoint.sections.all()) {
            put_block(name);
            put_block(bytes);
        }
        stream.write(reinterpret_cast<const char*>(&hash), sizeof hash);
        stream.close();
        if (!stream)
            throw InputError(fmt::format("cannot write {}: {}", temporary.string(),
                                         std::generic_category().message(errno)));
    });
}

Checkpoint read_checkpoint(const fs::path& path) {
    std::ifstream stream(path, std::ios::binary);
    if (!stream)
        throw InputError(fmt::format("checkpoint {}: cannot open it: {}", path.string(),
                                     std::generic_category().message(errno)));
    const std::string data((std::istreambuf_iterator<char>(stream)),
                           std::istreambuf_iterator<char>());
    if (stream.bad()) throw InputError(fmt::format("checkpoint {}: cannot read it", path.string()));
    constexpr std::size_t minimum = sizeof magic + 3 * sizeof(std::uint64_t);
    if (data.size() < minimum || data.compare(0, sizeof magic, magic, sizeof magic) != 0)
        throw InputError(fmt::format(
            "checkpoint {}: not an lbmtrace checkpoint ({} bytes, magic '{}')", path.string(),
            data.size(), data.substr(0, std::min(sizeof magic - 1, data.size()))));
    const std::string_view body(data.data(), data.size() - sizeof(std::uint64_t));
    std::uint64_t stored;
    std::memcpy(&stored, data.data() + body.size(), sizeof stored);
    const std::uint64_t computed = fnv1a(body);
    if (stored != computed)
        throw InputError(fmt::format(
            "checkpoint {}: checksum {:016x} computed over {} bytes, the file stores {:016x} (a "
            "truncated or altered file)",
            path.string(), computed, body.size(), stored));

    Cursor cursor(path, body.substr(sizeof magic));
    Checkpoint checkpoint;
    checkpoint.sections.source = path.string();
    try {
        const nlohmann::json header = nlohmann::json::parse(cursor.block("the header"));
        CheckpointIdentity& id = checkpoint.identity;
        id.format_version = header.at("format_version").get<int>();
        if (id.format_version != checkpoint_format_version)
            throw InputError(fmt::format("checkpoint {}: format_version is {}, this build reads {}",
                                         path.string(), id.format_version,
                                         checkpoint_format_version));
        id.command = header.at("command").get<std::string>();
        id.scene_name = header.at("scene_name").get<std::string>();
        id.scene_hash = header.at("scene_hash").get<std::string>();
        id.precision = header.at("precision").get<std::string>();
        id.backend = header.at("backend").get<std::string>();
        id.cells = header.at("cells").get<std::string>();
        id.run_settings = header.at("run_settings").get<std::string>();
        id.step = header.at("step").get<std::int64_t>();
    } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("checkpoint {}: header: {}", path.string(), e.what()));
    }
    const std::uint64_t count = cursor.u64("the section count");
    for (std::uint64_t i = 0; i < count; ++i) {
        const std::string name(cursor.block("a section name"));
        checkpoint.sections.put_bytes(name, std::string(cursor.block("a section")));
    }
    if (!cursor.done())
        throw InputError(fmt::format("checkpoint {}: {} bytes after the last section",
                                     path.string(), body.size() - sizeof magic - cursor.at()));
    return checkpoint;
}

void check_identity(const fs::path& path, const CheckpointIdentity& stored,
                    const CheckpointIdentity& expected) {
    const auto check = [&](const char* field, const std::string& was, const std::string& is) {
        if (was != is)
            throw InputError(fmt::format(
                "checkpoint {}: {} is '{}', this run's is '{}'; it belongs to another run and "
                "is not loaded",
                path.string(), field, was, is));
    };
    check("format_version", std::to_string(stored.format_version),
          std::to_string(expected.format_version));
    check("command", stored.command, expected.command);
    check("scene_hash", stored.scene_hash + " (scene " + stored.scene_name + ")",
          expected.scene_hash + " (scene " + expected.scene_name + ")");
    check("precision", stored.precision, expected.precision);
    check("backend", stored.backend, expected.backend);
    check("cells", stored.cells, expected.cells);
    check("run_settings", stored.run_settings, expected.run_settings);
}

fs::path checkpoint_path(const fs::path& dir, std::int64_t step) {
    return dir / fmt::format("step_{:09d}.ckpt", step);
}

std::vector<fs::path> list_checkpoints(const fs::path& dir) {
    std::vector<std::pair<std::int64_t, fs::path>> found;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() != 19 || name.rfind("step_", 0) != 0 || it->path().extension() != ".ckpt")
            continue;
        const std::string digits = name.substr(5, 9);
        if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
            continue;
        found.emplace_back(std::stoll(digits), it->path());
    }
    std::sort(found.begin(), found.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<fs::path> out;
    for (auto& f : found) out.push_back(std::move(f.second));
    return out;
}

void prune_checkpoints(const fs::path& dir, int keep) {
    const std::vector<fs::path> all = list_checkpoints(dir);
    for (std::size_t i = std::size_t(keep); i < all.size(); ++i) {
        std::error_code ec;
        fs::remove(all[i], ec);
        if (ec)
            throw InputError(fmt::format("cannot remove the old checkpoint {}: {}", all[i].string(),
                                         ec.message()));
    }
}

}  // namespace lbmtrace
