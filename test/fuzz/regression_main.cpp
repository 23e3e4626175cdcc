// Replays every file of test/fuzz/regressions/<target>/ (FUZZ_REGRESSION_DIR) through
// that fuzz target's LLVMFuzzerTestOneInput, as a gtest under ASan/UBSan (built by
// test/sanitize, run by `make test-sanitize`). A target aborts on a broken invariant and
// the sanitizers abort on memory errors or undefined behaviour, so a bug that comes back
// fails the run. The empty input is always replayed too.
#include <gtest/gtest.h>

#include <dirent.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<std::string> regressionFiles() {
  std::vector<std::string> files;
  if (DIR* d = opendir(FUZZ_REGRESSION_DIR)) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.empty() || name[0] == '.' || name == "README.md") continue;
      files.push_back(std::string(FUZZ_REGRESSION_DIR) + "/" + name);
    }
    closedir(d);
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzRegressions, EmptyInput) {
  EXPECT_EQ(LLVMFuzzerTestOneInput(nullptr, 0), 0);
}

TEST(FuzzRegressions, EveryFileReplays) {
  const std::vector<std::string> files = regressionFiles();
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in.good()) << "cannot read " << path;
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::printf("replaying %s (%zu bytes)\n", path.c_str(), bytes.size());
    EXPECT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()),
                                     bytes.size()),
              0);
  }
  if (files.empty()) std::printf("no regression inputs in %s\n", FUZZ_REGRESSION_DIR);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
