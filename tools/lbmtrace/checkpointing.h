#pragma once
// --checkpoint-every and --resume for simulate and run: where a run's checkpoints live, what
// identifies them, writing them (keeping the newest two) and finding the one to go on from.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/checkpoint_file.h"
#include "common/scene.h"

namespace lbmtrace::cli {

/// The flags, as simulate and run both take them.
struct CheckpointOptions {
    int every = 0;       ///< 0: no checkpoints
    std::string resume;  ///< the output folder of the run to go on with
};
void add_checkpoint_options(CLI::App& command, CheckpointOptions& options);

/// Hash of the scene as it is simulated: its canonical document (scene_to_json, after
/// --cells), so a reformatted file still matches and any changed value does not.
std::string scene_hash(const Scene& scene);

/// What the checkpoints of this run must carry; `run_settings` lists the flags that change
/// the outputs (steps, every, ...).
CheckpointIdentity checkpoint_identity(const std::string& command, const Scene& scene,
                                       const std::string& precision, const std::string& backend,
                                       const std::string& run_settings);

/// The output folder of a run: --resume DIR when given (then --out, if given too, must name
/// the same folder), else --out. InputError for a mismatch or a missing resume folder.
std::filesystem::path output_folder(const CheckpointOptions& options, const std::string& out,
                                    const std::filesystem::path& default_out);

/// The checkpoints of one run, in OUT/checkpoints.
class RunCheckpoints {
  public:
    RunCheckpoints(const std::filesystem::path& out, CheckpointIdentity identity, int every);

    std::filesystem::path folder() const { return folder_; }
    bool enabled() const { return every_ > 0; }
    /// Whether a checkpoint is written after `step`: every K steps, and when stopping.
    bool due(std::int64_t step, bool stopping) const {
        return every_ > 0 && (stopping || step % every_ == 0);
    }
    /// A fresh run into a folder: the checkpoints of an earlier run there go, so that the
    /// newest two are always this run's.
    void remove_earlier_run() const;
    /// --resume: the newest checkpoint that reads back whole. A damaged one is reported on
    /// stderr and the older one tried; one of another run (scene, precision, backend, cells,
    /// settings, format) is InputError at once, and so is finding no valid one. Nothing is
    /// written before it returns.
    Checkpoint newest_valid() const;
    /// After a resume from the checkpoint of `step`: removes the newer, damaged ones.
    void remove_newer_than(std::int64_t step) const;
    /// Writes the checkpoint of `step`, then keeps the newest two; returns its path.
    std::filesystem::path write(std::int64_t step, CheckpointSections sections);
    /// The last checkpoint written, or empty.
    const std::filesystem::path& last_written() const { return last_written_; }

  private:
    std::filesystem::path folder_;
    CheckpointIdentity identity_;
    int every_;
    std::filesystem::path last_written_;
};

/// The start of a run's outputs. With --resume: hands the newest valid checkpoint to
/// restore(checkpoint), which puts back the simulation and the outputs so far (nothing is
/// written before it returns), removes the damaged newer ones and returns true. Without: makes
/// the output folder, removes an earlier run's checkpoints there and returns false.
bool resume_or_start(const RunCheckpoints& checkpoints, const CheckpointOptions& options,
                     const std::filesystem::path& out, const std::string& scene_name, bool quiet,
                     const std::function<void(const Checkpoint&)>& restore);

/// What the command prints when a signal stopped it after `step`; returns its exit status,
/// 128 + the signal (130 for SIGINT, 143 for SIGTERM).
int report_interrupted(int signal, std::int64_t step, const RunCheckpoints& checkpoints,
                       const std::filesystem::path& out);

}  // namespace lbmtrace::cli
