// A result set is replaced as one folder (output/result_folder.hpp): never a mix of two sets,
// whatever stops the writer, and nothing left behind that the next write does not remove.
#include "output/result_folder.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>

#include "support/slurp.hpp"

namespace fs = std::filesystem;

namespace trajopt::output {
namespace {

class TempParent {
 public:
  TempParent() {
    static std::atomic<int> n{0};
    dir_ = fs::temp_directory_path() / ("trajopt_folder_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::create_directories(dir_);
  }
  ~TempParent() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }
  std::set<std::string> entries() const {
    std::set<std::string> s;
    for (const auto& e : fs::directory_iterator(dir_)) s.insert(e.path().filename().string());
    return s;
  }

 private:
  fs::path dir_;
};

FileSet set_of(const std::string& tag) {
  return {{"trajectory.csv", "t_s\r\n" + tag + "\r\n"}, {"events.csv", tag}, {"summary.csv", "key,value\r\nrun," + tag + "\r\n"}};
}

void expect_set(const fs::path& dir, const std::string& tag) {
  for (const auto& [name, content] : set_of(tag)) EXPECT_EQ(trajopt::testing::slurp(dir / name), content) << name;
}

TEST(ResultFolder, ANewSetReplacesTheWholeFolder) {
  TempParent p;
  const fs::path out = p.dir() / "r";
  write_result_folder(out, set_of("A"));
  expect_set(out, "A");
  write_result_folder(out, {{"summary.csv", "B"}});
  EXPECT_EQ(trajopt::testing::slurp(out / "summary.csv"), "B");
  EXPECT_FALSE(fs::exists(out / "trajectory.csv")) << "a file of the earlier set survived";
  EXPECT_EQ(p.entries(), std::set<std::string>{"r"}) << "staging folders left beside the result";
}

TEST(ResultFolder, AFailedWriteLeavesTheEarlierSetAsItWas) {
  TempParent p;
  const fs::path out = p.dir() / "r";
  write_result_folder(out, set_of("A"));
  EXPECT_THROW(write_result_folder(out, set_of("B"),
                                   [](std::size_t done) {
                                     if (done == 2) throw std::runtime_error("disk full");
                                   }),
               std::runtime_error);
  expect_set(out, "A");
  EXPECT_EQ(p.entries(), std::set<std::string>{"r"});
}

TEST(ResultFolder, AKilledWriterLeavesTheEarlierSetAndTheNextWriteRemovesItsStaging) {
  TempParent p;
  const fs::path out = p.dir() / "r";
  write_result_folder(out, set_of("A"));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // SIGKILL between two files: no destructor, no handler runs
    write_result_folder(out, set_of("B"), [](std::size_t done) {
      if (done == 2) ::raise(SIGKILL);
    });
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  expect_set(out, "A");
  const std::string staging = ".r.tmp-" + std::to_string(child) + "-";
  bool left = false;
  for (const auto& name : p.entries()) left |= name.rfind(staging, 0) == 0;
  ASSERT_TRUE(left) << "the killed writer's staging folder should still be there";
  write_result_folder(out, set_of("C"));
  expect_set(out, "C");
  EXPECT_EQ(p.entries(), std::set<std::string>{"r"}) << "the dead writer's staging folder was not removed";
}

TEST(ResultFolder, AFolderWithOtherFilesIsNeverReplaced) {
  TempParent p;
  const fs::path out = p.dir() / "mine";
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "keep";
  std::ofstream(out / "summary.csv") << "old";
  const std::string why = unusable_result_folder(out);
  EXPECT_NE(why.find("notes.txt"), std::string::npos) << why;
  EXPECT_THROW(write_result_folder(out, set_of("B")), std::runtime_error);
  EXPECT_EQ(trajopt::testing::slurp(out / "notes.txt"), "keep");
  EXPECT_EQ(trajopt::testing::slurp(out / "summary.csv"), "old");
  EXPECT_EQ(p.entries(), std::set<std::string>{"mine"});
  // An earlier result set (with a temporary of an older writer) is replaceable; so is an empty folder.
  fs::remove(out / "notes.txt");
  std::ofstream(out / "trajectory.csv.tmp-12345") << "partial";
  EXPECT_EQ(unusable_result_folder(out), "");
  fs::create_directories(p.dir() / "empty");
  EXPECT_EQ(unusable_result_folder(p.dir() / "empty"), "");
}

TEST(ResultFolder, AFolderThatCannotBeCreatedIsUnusable) {
  // /proc accepts no new folders, not even from root (for whom access(W_OK) says yes).
  EXPECT_NE(unusable_result_folder("/proc/trajopt_nope"), "");
  EXPECT_NE(unusable_result_folder("/"), "");
}

}  // namespace
}  // namespace trajopt::output
