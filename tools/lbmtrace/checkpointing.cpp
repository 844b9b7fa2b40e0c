#include "tools/lbmtrace/checkpointing.h"

#include <cstdio>
#include <system_error>

#include <fmt/format.h>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/interrupt.h"

namespace lbmtrace::cli {

namespace fs = std::filesystem;

void add_checkpoint_options(CLI::App& command, CheckpointOptions& options) {
    command
        .add_option("--checkpoint-every", options.every,
                    "write a checkpoint of the whole state every K steps into OUT/checkpoints "
                    "(the newest two are kept; SIGINT and SIGTERM write one too)")
        ->check(CLI::PositiveNumber);
    command.add_option("--resume", options.resume,
                       "go on with the run in output folder DIR from its newest valid checkpoint "
                       "(same scene file and flags)");
}

std::string scene_hash(const Scene& scene) {
    return fnv1a_hex(scene_to_json(scene).dump());
}

CheckpointIdentity checkpoint_identity(const std::string& command, const Scene& scene,
                                       const std::string& precision, const std::string& backend,
                                       const std::string& run_settings) {
    CheckpointIdentity id;
    id.command = command;
    id.scene_name = scene.name;
    id.scene_hash = scene_hash(scene);
    id.precision = precision;
    id.backend = backend;
    id.cells = fmt::format("{}x{}x{}", scene.cells.x, scene.cells.y, scene.cells.z);
    id.run_settings = run_settings;
    return id;
}

fs::path output_folder(const CheckpointOptions& options, const std::string& out,
                       const fs::path& default_out) {
    if (options.resume.empty()) return out.empty() ? default_out : fs::path(out);
    const fs::path folder = options.resume;
    std::error_code ec;
    if (!fs::is_directory(folder / "checkpoints", ec))
        throw InputError(fmt::format("--resume {}: {} is not a folder; nothing to resume",
                                     folder.string(), (folder / "checkpoints").string()));
    if (!out.empty() && !fs::equivalent(out, folder, ec))
        throw InputError(
            fmt::format("--out {} --resume {}: a resumed run writes into the folder it resumes",
                        out, folder.string()));
    return folder;
}

RunCheckpoints::RunCheckpoints(const fs::path& out, CheckpointIdentity identity, int every)
    : folder_(out / "checkpoints"), identity_(std::move(identity)), every_(every) {}

void RunCheckpoints::remove_earlier_run() const {
    for (const fs::path& file : list_checkpoints(folder_)) {
        std::error_code ec;
        fs::remove(file, ec);
        if (ec)
            throw InputError(fmt::format("cannot remove the earlier run's checkpoint {}: {}",
                                         file.string(), ec.message()));
    }
}

Checkpoint RunCheckpoints::newest_valid() const {
    const std::vector<fs::path> files = list_checkpoints(folder_);
    if (files.empty())
        throw InputError(
            fmt::format("--resume: {} holds no checkpoint (step_*.ckpt)", folder_.string()));
    std::string problems;
    for (const fs::path& file : files) {
        Checkpoint checkpoint;
        try {
            checkpoint = read_checkpoint(file);
        } catch (const InputError& e) {
            fmt::print(stderr, "lbmtrace: warning: {}; trying an older checkpoint\n", e.what());
            problems += fmt::format("\n  {}", e.what());
            continue;
        }
        check_identity(file, checkpoint.identity, identity_);
        if (checkpoint_path(folder_, checkpoint.identity.step).filename() != file.filename())
            throw InputError(fmt::format("checkpoint {}: it holds step {}, its name says otherwise",
                                         file.string(), checkpoint.identity.step));
        return checkpoint;
    }
    throw InputError(
        fmt::format("--resume: no valid checkpoint in {}:{}", folder_.string(), problems));
}

void RunCheckpoints::remove_newer_than(std::int64_t step) const {
    for (const fs::path& file : list_checkpoints(folder_)) {
        if (file.filename() <= checkpoint_path(folder_, step).filename()) break;
        std::error_code ec;
        fs::remove(file, ec);
        fmt::print(stderr, "lbmtrace: removed the damaged checkpoint {}\n", file.string());
    }
}

fs::path RunCheckpoints::write(std::int64_t step, CheckpointSections sections) {
    Checkpoint checkpoint{identity_, std::move(sections)};
    checkpoint.identity.step = step;
    const fs::path path = checkpoint_path(folder_, step);
    write_checkpoint(path, checkpoint);
    prune_checkpoints(folder_, 2);
    last_written_ = path;
    return path;
}

bool resume_or_start(const RunCheckpoints& checkpoints, const CheckpointOptions& options,
                     const fs::path& out, const std::string& scene_name, bool quiet,
                     const std::function<void(const Checkpoint&)>& restore) {
    if (!options.resume.empty()) {
        const Checkpoint checkpoint = checkpoints.newest_valid();
        restore(checkpoint);
        checkpoints.remove_newer_than(checkpoint.identity.step);
        // A run killed in the middle of a write left that write's temporary in the folder.
        remove_stale_temporaries(out);
        if (!quiet)
            fmt::print("resuming {} at step {} from {}\n", scene_name, checkpoint.identity.step,
                       checkpoint_path(checkpoints.folder(), checkpoint.identity.step).string());
        return true;
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec)
        throw InputError(fmt::format("--out {}: cannot create it: {}", out.string(), ec.message()));
    if (checkpoints.enabled()) checkpoints.remove_earlier_run();
    return false;
}

int report_interrupted(int signal, std::int64_t step, const RunCheckpoints& checkpoints,
                       const fs::path& out) {
    if (checkpoints.enabled())
        fmt::print(stderr,
                   "lbmtrace: stopped by {} after step {}; checkpoint {}; go on with --resume "
                   "{}\n",
                   signal_name(signal), step, checkpoints.last_written().string(), out.string());
    else
        fmt::print(stderr,
                   "lbmtrace: stopped by {} after step {}; the outputs in {} are complete up to "
                   "the last output step (no checkpoint: --checkpoint-every is off)\n",
                   signal_name(signal), step, out.string());
    return 128 + signal;
}

}  // namespace lbmtrace::cli
