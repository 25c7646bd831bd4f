// Tests of atomic output files: the target only ever holds complete content,
// and no temporary is left behind on success, failure or abandonment.
#include "wristcompass/internal/atomic_file.h"

#include <dirent.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "testing/scratch_dir.h"

namespace wc {
namespace {

// A fresh folder `name` in the scratch folder of this test program.
std::string Dir(const std::string& name) {
  const std::string d = test::ScratchPath(name);
  std::filesystem::create_directories(d);
  return d;
}

std::vector<std::string> List(const std::string& dir) {
  std::vector<std::string> names;
  DIR* d = opendir(dir.c_str());
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicFile, CommitWritesAndLeavesNoTemporary) {
  const std::string dir = Dir("commit");
  const std::string path = dir + "/out.txt";
  std::string error;
  {
    AtomicFile f(path);
    ASSERT_TRUE(f.ok());
    f.stream() << "hello\n";
    EXPECT_TRUE(List(dir).size() == 1 && List(dir)[0] != "out.txt");  // only the temporary
    ASSERT_TRUE(f.Commit(&error)) << error;
    EXPECT_FALSE(f.Commit(&error));  // a second commit is refused
  }
  EXPECT_EQ(Slurp(path), "hello\n");
  EXPECT_EQ(List(dir), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, OldContentSurvivesUntilCommitAndWithoutIt) {
  const std::string dir = Dir("keep");
  const std::string path = dir + "/out.txt";
  std::string error;
  ASSERT_TRUE(WriteFileAtomic(path, "old", &error)) << error;
  {
    AtomicFile f(path);
    f.stream() << "new content";
    f.stream().flush();
    EXPECT_EQ(Slurp(path), "old");
    // Destroyed without Commit(): abandoned.
  }
  EXPECT_EQ(Slurp(path), "old");
  EXPECT_EQ(List(dir), std::vector<std::string>{"out.txt"});
  ASSERT_TRUE(WriteFileAtomic(path, "new", &error)) << error;
  EXPECT_EQ(Slurp(path), "new");
}

TEST(AtomicFile, MissingDirectoryFailsWithReason) {
  const std::string path = Dir("missing") + "/no/such/dir/out.txt";
  std::string error;
  AtomicFile f(path);
  EXPECT_FALSE(f.ok());
  EXPECT_FALSE(f.Commit(&error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
  EXPECT_FALSE(WriteFileAtomic(path, "x", &error));
}

TEST(AtomicFile, RenameFailureRemovesTemporary) {
  // The target is an existing non-empty directory: rename() over it fails.
  const std::string dir = Dir("rename");
  const std::string target = dir + "/target";
  std::system(("mkdir -p '" + target + "/child'").c_str());
  std::string error;
  EXPECT_FALSE(WriteFileAtomic(target, "x", &error));
  EXPECT_NE(error.find("rename"), std::string::npos) << error;
  EXPECT_EQ(List(dir), std::vector<std::string>{"target"});
}

TEST(AtomicFile, TwoWritersInOneProcessDoNotCollide) {
  const std::string dir = Dir("two");
  const std::string path = dir + "/out.txt";
  std::string error;
  AtomicFile a(path), b(path);
  a.stream() << "from a";
  b.stream() << "from b";
  ASSERT_TRUE(a.Commit(&error)) << error;
  EXPECT_EQ(Slurp(path), "from a");
  ASSERT_TRUE(b.Commit(&error)) << error;
  EXPECT_EQ(Slurp(path), "from b");
}

}  // namespace
}  // namespace wc
