// The file-level task operations of tasks/task_files.h (the `tasks` commands' work).

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/tasks/task_files.h"
#include "test_util.h"

namespace justask::tasks {
namespace {

using justask::testing::messageOf;

R2RTask task(const std::string& id, const std::string& scan) {
  R2RTask t;
  t.pathId = id;
  t.scan = scan;
  t.path = {"a", "b"};
  t.instructions = {"go", "walk"};
  return t;
}

TEST(TaskFiles, FilterByScansSplitsAndNamesTheMissingScans) {
  TaskSet all;
  all.add(task("1", "s1"));
  all.add(task("2", "s2"));
  all.add(task("3", "s1"));
  const ScanFilter f = filterByScans(all, "all.json", {"s1", "s9"});
  EXPECT_EQ(f.in.tasks().size(), 2u);
  EXPECT_EQ(f.in.episodes().size(), 4u);
  EXPECT_EQ(f.rest.tasks().size(), 1u);
  EXPECT_EQ(f.rest.tasks()[0].scan, "s2");
  EXPECT_EQ(f.missing, std::vector<std::string>{"s9"});
  const std::string msg = messageOf<InvalidArgument>([&] { filterByScans(all, "all.json", {"s7", "s8"}); });
  EXPECT_NE(msg.find("no task of all.json is in scans s7, s8"), std::string::npos) << msg;
}

TEST(TaskFiles, MissingInputsAreNamed) {
  const std::string dir = justask::testing::freshDir("task_files");
  EXPECT_NE(messageOf<Error>([&] { augmentedTaskSet(dir + "/none.jsonl", "", 0); }).find("none.jsonl"),
            std::string::npos);
  EXPECT_NE(messageOf<Error>([&] { sampledTaskSet(dir, dir + "/scans.json", {}, PathSampleOptions{}); })
                .find("scans.json"),
            std::string::npos);
  EXPECT_NE(messageOf<Error>([&] { generateTaskSet(dir + "/house.glb", dir + "/g.json", TaskGenOptions{}, 1); })
                .find("house.glb"),
            std::string::npos);
}

}  // namespace
}  // namespace justask::tasks
