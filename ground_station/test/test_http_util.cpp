#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "ground_station/http_util.h"

using namespace ground_station;

TEST(Origins, DefaultsAreThePagesOwnOrigins) {
  const auto a = allowedOrigins("", "127.0.0.1", 8080);
  EXPECT_TRUE(originAllowed("http://127.0.0.1:8080", a));
  EXPECT_TRUE(originAllowed("http://localhost:8080", a));
  EXPECT_TRUE(originAllowed("HTTP://LOCALHOST:8080/", a));
  EXPECT_TRUE(originAllowed("", a));  // not a browser
  EXPECT_FALSE(originAllowed("http://localhost:8081", a));
  EXPECT_FALSE(originAllowed("http://evil.example", a));
  EXPECT_FALSE(originAllowed("null", a));
  EXPECT_FALSE(originAllowed("http://localhost:8080.evil.example", a));
  const auto b = allowedOrigins("", "192.168.1.5", 9000);
  EXPECT_TRUE(originAllowed("http://192.168.1.5:9000", b));
  const auto c = allowedOrigins("http://a.example:1, http://b.example:2", "127.0.0.1", 8080);
  EXPECT_TRUE(originAllowed("http://b.example:2", c));
  EXPECT_FALSE(originAllowed("http://localhost:8080", c));
  EXPECT_TRUE(originAllowed("http://anything", allowedOrigins("*", "127.0.0.1", 8080)));
}

TEST(Origins, HostHeader) {
  const auto a = allowedOrigins("", "127.0.0.1", 8080);
  EXPECT_TRUE(hostAllowed("127.0.0.1:8080", a));
  EXPECT_TRUE(hostAllowed("LOCALHOST:8080", a));
  EXPECT_TRUE(hostAllowed("", a));
  EXPECT_FALSE(hostAllowed("evil.example:8080", a));  // DNS rebinding
  EXPECT_FALSE(hostAllowed("localhost", a));           // another port (80)
  EXPECT_TRUE(hostAllowed("anything", allowedOrigins("*", "127.0.0.1", 8080)));
}

TEST(Percent, Decode) {
  std::string out;
  EXPECT_TRUE(percentDecode("/a%20b%2F", &out));
  EXPECT_EQ(out, "/a b/");
  EXPECT_FALSE(percentDecode("/a%2", &out));
  EXPECT_FALSE(percentDecode("/a%zz", &out));
  EXPECT_FALSE(percentDecode("%", &out));
}

class StaticPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/gs_static_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    base_ = tmpl;
    root_ = base_ + "/www";
    mkdir(root_.c_str(), 0755);
    mkdir((root_ + "/js").c_str(), 0755);
    mkdir((root_ + "/sub").c_str(), 0755);
    std::ofstream(root_ + "/index.html") << "<html>";
    std::ofstream(root_ + "/js/app.js") << "1";
    std::ofstream(root_ + "/sub/index.html") << "sub";
    std::ofstream(base_ + "/secret.txt") << "secret";
    ASSERT_EQ(symlink((base_ + "/secret.txt").c_str(), (root_ + "/escape.txt").c_str()), 0);
    ASSERT_EQ(symlink((root_ + "/js/app.js").c_str(), (root_ + "/inside.js").c_str()), 0);
  }
  void TearDown() override { std::system(("rm -rf " + base_).c_str()); }
  bool ok(const char* target, std::string* path = nullptr) {
    std::string p, why;
    const bool r = resolveStaticPath(root_, target, &p, &why);
    if (path) *path = p;
    return r;
  }
  std::string base_, root_;
};

TEST_F(StaticPaths, ServesFilesUnderTheRoot) {
  std::string p;
  ASSERT_TRUE(ok("/", &p));
  EXPECT_EQ(p.substr(p.size() - 11), "/index.html");
  ASSERT_TRUE(ok("/js/app.js?v=3#x", &p));
  EXPECT_EQ(p.substr(p.size() - 10), "/js/app.js");
  EXPECT_TRUE(ok("/sub/"));
  EXPECT_TRUE(ok("/inside.js"));  // a symlink that stays inside
  EXPECT_TRUE(ok("/js%2Fapp.js"));
}

TEST_F(StaticPaths, RefusesEscapesAndOddPaths) {
  for (const char* bad : {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt", "/js/%2E%2E/index.html",
                          "/./index.html", "/escape.txt", "/js", "/missing.html", "//etc/passwd", "/js//app.js",
                          "relative", "", "/a%00b", "/js\\app.js", "/%zz"}) {
    EXPECT_FALSE(ok(bad)) << bad;
  }
  std::string p, why;
  EXPECT_FALSE(resolveStaticPath(base_ + "/nothing", "/index.html", &p, &why));
}

TEST(Mime, Types) {
  EXPECT_EQ(mimeType("/a/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mimeType("x.JS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mimeType("x.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mimeType("x.svg"), "image/svg+xml");
  EXPECT_EQ(mimeType("a.d/file"), "application/octet-stream");
  EXPECT_EQ(mimeType("x.weird"), "application/octet-stream");
}
