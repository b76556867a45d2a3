#include "ctfit/util/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

namespace ctfit {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ctfit_atomic_" + name + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
  const fs::path d = FreshDir("write");
  WriteTextFileAtomically((d / "a.json").string(), "hello");
  EXPECT_EQ(Slurp(d / "a.json"), "hello");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
}

TEST(AtomicFile, UncommittedTemporaryVanishesAndTargetIsUntouched) {
  const fs::path d = FreshDir("abandon");
  WriteTextFileAtomically((d / "a.json").string(), "old");
  {
    TemporaryFile t((d / "a.json").string());
    EXPECT_EQ(fs::path(t.path()).extension(), ".json");
    std::ofstream(t.path()) << "half-writ";
  }
  EXPECT_EQ(Slurp(d / "a.json"), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
}

TEST(AtomicFile, FailsClearlyForAMissingFolder) {
  EXPECT_THROW(WriteTextFileAtomically("/nonexistent-folder/x.json", "x"), std::runtime_error);
}

TEST(AtomicFile, WritesIntoDevicesInsteadOfReplacingThem) {
  WriteTextFileAtomically("/dev/null", "discarded");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_THROW(TemporaryFile("/dev/null"), std::runtime_error);
}

TEST(AtomicFile, RefusesToOverwriteAnInput) {
  const fs::path d = FreshDir("input");
  WriteTextFileAtomically((d / "in.png").string(), "x");
  EXPECT_THROW(CheckOutputIsNotAnInput((d / "in.png").string(), {(d / "in.png").string()}),
               std::invalid_argument);
  EXPECT_THROW(CheckOutputIsNotAnInput((d / "." / "in.png").string(), {(d / "in.png").string()}),
               std::invalid_argument);
  EXPECT_NO_THROW(CheckOutputIsNotAnInput((d / "out.json").string(), {(d / "in.png").string()}));
}

TEST(AtomicFile, NewFileTakesTheUmaskModeAndAnOverwrittenOneKeepsItsOwn) {
  const fs::path d = FreshDir("mode");
  const mode_t old_mask = umask(027);
  WriteTextFileAtomically((d / "new.json").string(), "a");
  umask(old_mask);
  EXPECT_EQ(fs::status(d / "new.json").permissions(), fs::perms(0640));
  fs::permissions(d / "new.json", fs::perms(0604));
  WriteTextFileAtomically((d / "new.json").string(), "b");
  EXPECT_EQ(fs::status(d / "new.json").permissions(), fs::perms(0604));
  EXPECT_EQ(Slurp(d / "new.json"), "b");
}

}  // namespace
}  // namespace ctfit
