// Replays the fuzz_goal inputs (fuzz/corpus/fuzz_goal: the seeds; fuzz/regressions/fuzz_goal:
// every finding, named after the bug) through the fuzz target itself, compiled here with the
// package's compiler and without libFuzzer. A violated property aborts the test.
#include <gtest/gtest.h>

#include <dirent.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size);

namespace {

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> files;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != "..") files.push_back(dir + "/" + name);
    }
    closedir(d);
  }
  return files;
}

void replay(const std::string& dir, std::size_t at_least) {
  const std::vector<std::string> files = filesIn(dir);
  EXPECT_GE(files.size(), at_least) << dir;
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    std::ifstream in(path, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    EXPECT_EQ(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()), 0);
  }
}

}  // namespace

TEST(FuzzGoalReplay, Seeds) {
  replay(RGP_SOURCE_DIR "/fuzz/corpus/fuzz_goal", 10);
}

// subnormal_force_zero_torque: max_finger_force 4.9e-324 N was accepted and gave a torque limit
// of 0 (= hardware maximum). tactile_inf_lifts_force_cap: an infinite tactile cell made the
// contact lever NaN, and the close then ran at close_torque_nm above the goal's force cap.
// infinite_proximal_infinite_open_target: an infinite joint reading became an infinite finger
// target. naive_non_unit_start_quaternion: the naive controller commanded the goal's start
// orientation (norm 1.0000019, accepted within 1e-3) without normalising it.
// nonfinite_joint_nan_palm_target: joint readings of 1e300 and inf rad made the robust Z
// alignment's pivot NaN, and the regrasp commanded a NaN palm position.
TEST(FuzzGoalReplay, Regressions) {
  replay(RGP_SOURCE_DIR "/fuzz/regressions/fuzz_goal", 5);
}
