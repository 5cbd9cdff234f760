#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "support/temp_dir.h"

namespace phasefusion {
namespace {

TEST(AtomicFile, CommitWritesWholeFileAndNoTemporaryRemains) {
    test::TempDir dir;
    write_file_atomic(dir / "a.txt", "hello");
    EXPECT_EQ(read_file(dir / "a.txt"), "hello");
    EXPECT_EQ(test::count_entries(dir.path()), 1u);
}

TEST(AtomicFile, UncommittedWriteLeavesOldContentAndNoTemporary) {
    test::TempDir dir;
    write_file_atomic(dir / "a.txt", "old");
    {
        AtomicFile f(dir / "a.txt");
        f.write("new and partial");
    }
    EXPECT_EQ(read_file(dir / "a.txt"), "old");
    EXPECT_EQ(test::count_entries(dir.path()), 1u);
}

TEST(AtomicFile, MissingFolderIsAnIoErrorNamingThePath) {
    test::TempDir dir;
    try {
        write_file_atomic(dir / "no" / "a.txt", "x");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io);
        EXPECT_NE(std::string(e.what()).find("a.txt"), std::string::npos) << e.what();
    }
}

TEST(AtomicDirectory, CommitRenamesAndAbortRemoves) {
    test::TempDir dir;
    {
        AtomicDirectory d(dir / "out", false);
        write_file_atomic(d.path() / "x", "1");
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
    EXPECT_EQ(test::count_entries(dir.path()), 0u);
    {
        AtomicDirectory d(dir / "out", false);
        write_file_atomic(d.path() / "x", "1");
        d.commit();
    }
    EXPECT_EQ(read_file(dir / "out" / "x"), "1");
    EXPECT_THROW(AtomicDirectory(dir / "out", false), Error);
    {
        AtomicDirectory d(dir / "out", true);
        write_file_atomic(d.path() / "y", "2");
        d.commit();
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "x"));
    EXPECT_EQ(read_file(dir / "out" / "y"), "2");
    EXPECT_EQ(test::count_entries(dir.path()), 1u);
}

}  // namespace
}  // namespace phasefusion
