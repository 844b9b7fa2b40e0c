// Every file of the fuzzing corpus (tests/fuzz/corpus/<target>/: seeds and the inputs that
// crashed a parser once) through the same code its libFuzzer target runs
// (tests/fuzz/fuzz_inputs.h), in the normal build: each is read or refused with the parser's
// own error, which names the file, and nothing else escapes. A regression of a fixed finding
// shows here without a fuzzing build.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "tests/fuzz/fuzz_inputs.h"

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> corpus_files(const std::string& target) {
    const fs::path dir = fs::path(LBMTRACE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir)) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

/// Runs `read` on each file of the corpus: read, or an InputError naming the file. Prints one
/// line per file and returns how many were read.
template <typename Read>
int read_corpus(const std::string& target, Read&& read, std::size_t min_files = 4) {
    const std::vector<fs::path> files = corpus_files(target);
    EXPECT_GE(files.size(), min_files) << target;
    int accepted = 0;
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        try {
            read(file);
            ++accepted;
            std::printf("  %s: read\n", file.filename().c_str());
        } catch (const lbmtrace::InputError& e) {
            const std::string message = e.what();
            std::printf("  %s: refused: %.160s\n", file.filename().c_str(), message.c_str());
            EXPECT_NE(message.find(file.string()), std::string::npos)
                << "the message does not name the file: " << message;
        }
    }
    std::printf("%s: %d of %zu files read, the others refused\n", target.c_str(), accepted,
                files.size());
    return accepted;
}

TEST(FuzzCorpus, SceneFilesAreReadOrRefusedNamingTheFile) {
    // The golden scenes are among the seeds: the reader must accept some.
    EXPECT_GE(read_corpus("scene", lbmtrace::fuzz::read_scene_input), 8);
}

TEST(FuzzCorpus, ImagesAreReadOrRefusedNamingTheFile) {
    EXPECT_GE(read_corpus("image", lbmtrace::fuzz::read_image_input), 8);
}

TEST(FuzzCorpus, VdbFilesAreReadOrRefusedNamingTheFile) {
    // The seeds are valid. snapshot/ holds the two files that crashed the reader: their grid
    // list still reads, their corrupt grids are refused (tests/cli/corrupt_volume_test.cpp).
    EXPECT_GE(read_corpus("vdb", lbmtrace::fuzz::read_vdb_input), 5);
    read_corpus("snapshot", lbmtrace::fuzz::read_vdb_input, 2);
}

TEST(FuzzCorpus, RayLogLinesParseOrAreRefused) {
    const std::vector<fs::path> files = corpus_files("ray_log");
    EXPECT_GE(files.size(), 4u);
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        std::ifstream in(file, std::ios::binary);
        const std::string text{std::istreambuf_iterator<char>(in),
                               std::istreambuf_iterator<char>()};
        EXPECT_NO_THROW(lbmtrace::fuzz::read_ray_log_input(text));
    }
}

}  // namespace
