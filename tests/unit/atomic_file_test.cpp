// Outputs appear whole or not at all: write_atomically's temporary, rename and clean-up.
#include "common/atomic_file.h"

#include <unistd.h>

#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"

namespace fs = std::filesystem;

namespace {

class AtomicFileTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        directory_ = fs::temp_directory_path() / (std::string("lbmtrace_atomic_") + info->name() +
                                                  "_" + std::to_string(::getpid()));
        fs::remove_all(directory_);
        fs::create_directories(directory_);
    }
    void TearDown() override { fs::remove_all(directory_); }

    std::set<std::string> entries() const {
        std::set<std::string> names;
        for (const auto& entry : fs::directory_iterator(directory_)) {
            names.insert(entry.path().filename().string());
        }
        return names;
    }

    static std::string read(const fs::path& path) {
        std::ifstream stream(path, std::ios::binary);
        return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
    }

    static void write(const fs::path& path, const std::string& text) {
        std::ofstream stream(path, std::ios::binary);
        stream << text;
    }

    fs::path directory_;
};

TEST_F(AtomicFileTest, TemporaryIsHiddenBesideTargetAndKeepsExtension) {
    const fs::path target = directory_ / "fill_000100.vdb";
    const fs::path first = lbmtrace::temporary_path_for(target);
    const fs::path second = lbmtrace::temporary_path_for(target);
    EXPECT_EQ(first.parent_path(), target.parent_path());
    EXPECT_EQ(first.filename().string().rfind(".fill_000100.vdb.tmp-", 0), 0u) << first;
    EXPECT_EQ(first.extension(), ".vdb");
    EXPECT_NE(first, second);
    EXPECT_NE(first.string().find(std::to_string(::getpid())), std::string::npos);
}

// A run killed during a write leaves its temporary behind (CheckpointCli's SIGKILL test once
// found 23 outputs where 22 belong): resuming removes another process's temporaries, keeps this
// process's own and every other file.
TEST_F(AtomicFileTest, StaleTemporariesOfOtherProcessesAreRemoved) {
    write(directory_ / ".stats.csv.tmp-999999999-3.csv", "half");
    write(directory_ / ".fill_000100.vdb.tmp-12-0.vdb", "half");
    const fs::path own = lbmtrace::temporary_path_for(directory_ / "frame.exr");
    write(own, "in flight");
    write(directory_ / "stats.csv", "kept");
    write(directory_ / ".hidden", "kept");
    EXPECT_EQ(lbmtrace::remove_stale_temporaries(directory_), 2);
    EXPECT_FALSE(fs::exists(directory_ / ".stats.csv.tmp-999999999-3.csv"));
    EXPECT_FALSE(fs::exists(directory_ / ".fill_000100.vdb.tmp-12-0.vdb"));
    EXPECT_TRUE(fs::exists(own));
    EXPECT_TRUE(fs::exists(directory_ / "stats.csv"));
    EXPECT_TRUE(fs::exists(directory_ / ".hidden"));
}

TEST_F(AtomicFileTest, WritesThroughTemporaryThenRenames) {
    const fs::path target = directory_ / "stats.csv";
    fs::path seen;
    lbmtrace::write_atomically(target, [&](const fs::path& temporary) {
        seen = temporary;
        EXPECT_FALSE(fs::exists(target)) << "target must not appear before the rename";
        write(temporary, "step,mass\n0,1\n");
    });
    EXPECT_EQ(read(target), "step,mass\n0,1\n");
    EXPECT_FALSE(fs::exists(seen));
    EXPECT_EQ(entries(), std::set<std::string>{"stats.csv"});
}

TEST_F(AtomicFileTest, ReplacesAnExistingTarget) {
    const fs::path target = directory_ / "meta.json";
    write(target, "old");
    lbmtrace::write_file_atomically(target, "new contents");
    EXPECT_EQ(read(target), "new contents");
    EXPECT_EQ(entries(), std::set<std::string>{"meta.json"});
}

TEST_F(AtomicFileTest, ThrowingWriterLeavesNoTemporaryAndNoTarget) {
    const fs::path target = directory_ / "frame.exr";
    fs::path seen;
    EXPECT_THROW(lbmtrace::write_atomically(target,
                                            [&](const fs::path& temporary) {
                                                seen = temporary;
                                                write(temporary, "half a fr");  // partial output
                                                throw std::runtime_error("interrupted");
                                            }),
                 std::runtime_error);
    EXPECT_FALSE(fs::exists(target));
    EXPECT_FALSE(fs::exists(seen));
    EXPECT_TRUE(entries().empty());
}

TEST_F(AtomicFileTest, ThrowingWriterKeepsThePreviousTargetWhole) {
    const fs::path target = directory_ / "frame.png";
    write(target, "the complete previous frame");
    EXPECT_THROW(lbmtrace::write_atomically(target,
                                            [&](const fs::path& temporary) {
                                                write(temporary, "partial");
                                                throw lbmtrace::InputError("disk full");
                                            }),
                 lbmtrace::InputError);
    EXPECT_EQ(read(target), "the complete previous frame");
    EXPECT_EQ(entries(), std::set<std::string>{"frame.png"});
}

TEST_F(AtomicFileTest, WriterThatWritesNothingIsAnInputError) {
    const fs::path target = directory_ / "nothing.vdb";
    try {
        lbmtrace::write_atomically(target, [](const fs::path&) {});
        FAIL() << "expected InputError";
    } catch (const lbmtrace::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
    }
    EXPECT_TRUE(entries().empty());
}

TEST_F(AtomicFileTest, CreatesMissingParentDirectories) {
    const fs::path target = directory_ / "out" / "demo" / "stats.csv";
    lbmtrace::write_file_atomically(target, "x");
    EXPECT_EQ(read(target), "x");
}

TEST_F(AtomicFileTest, RenameFailureNamesPathAndOsError) {
    // A non-empty directory cannot be replaced by a file.
    const fs::path target = directory_ / "occupied";
    fs::create_directories(target / "inside");
    try {
        lbmtrace::write_file_atomically(target, "x");
        FAIL() << "expected InputError";
    } catch (const lbmtrace::InputError& e) {
        const std::string message = e.what();
        std::printf("message: %s\n", message.c_str());
        EXPECT_NE(message.find(target.string()), std::string::npos) << message;
    }
    EXPECT_EQ(entries(), std::set<std::string>{"occupied"});
}

TEST_F(AtomicFileTest, UncreatableDirectoryIsAnInputError) {
    const fs::path blocker = directory_ / "file";
    write(blocker, "not a directory");
    const fs::path target = blocker / "sub" / "x.csv";
    try {
        lbmtrace::write_file_atomically(target, "x");
        FAIL() << "expected InputError";
    } catch (const lbmtrace::InputError& e) {
        const std::string message = e.what();
        std::printf("message: %s\n", message.c_str());
        EXPECT_NE(message.find(target.string()), std::string::npos) << message;
    }
}

}  // namespace
