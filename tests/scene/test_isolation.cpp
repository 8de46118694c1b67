// The model reader in its child process (issue 15): whatever the reader does — crash,
// overflow its stack, allocate without end, never finish, throw — loadScene answers with
// one error naming the file and the reader, and a good file comes back exactly as read
// in process. The test-only hook runs inside the reader (so inside the child) right after
// Coin parsed the file: it stands in for a third-party parser's bug.
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <filesystem>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../../src/scene/loaders.h"  // g_vrml_parsed_hook (test-only)
#include "test_paths.h"
#include "tourgen/base/limits.h"
#include "tourgen/scene/load.h"

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif

namespace tourgen {
namespace {

using test::sourcePath;

#ifdef UNDER_ASAN
constexpr bool kUnderAsan = true;
#else
constexpr bool kUnderAsan = false;
#endif

/// Sets the hook for one test and clears it (and the limits) afterwards.
struct Hook {
  explicit Hook(void (*h)(const std::string&, SoNode*)) { g_vrml_parsed_hook = h; }
  ~Hook() {
    g_vrml_parsed_hook = nullptr;
    setMemoryBudgetBytes(0);
    setLoadTimeoutSeconds(0);
  }
};

std::string errorOf(const Diagnostics& d) { return d.firstError() ? d.firstError()->message : "(no error)"; }

int g_depth_sink = 0;
int recurse(int n) {  // no tail call: each level keeps a frame; ends only when the stack does
  volatile char frame[512];
  frame[0] = static_cast<char>(n);
  if (n < 0) return 0;  // never: n counts up from 0 (keeps the compiler from calling it endless)
  return recurse(n + 1) + frame[0] + g_depth_sink;
}

TEST(Isolation, AGoodFileComesBackExactlyAsReadInProcess) {
  for (const char* file : {"tests/data/good/use_instances.wrl", "tests/data/good/missing_texture.wrl",
                           "tests/data/good/two_triangles.gltf", "tests/data/good/box.obj"}) {
    LoadOptions here;
    here.in_process = true;
    Diagnostics d1, d2;
    auto a = loadScene(sourcePath(file), here, d1);
    auto b = loadScene(sourcePath(file), {}, d2);
    ASSERT_TRUE(a && b) << file << ": " << errorOf(d2);
    EXPECT_EQ(a->format, b->format);
    EXPECT_EQ(a->positions, b->positions) << file;
    EXPECT_EQ(a->normals, b->normals) << file;
    EXPECT_EQ(a->uvs, b->uvs) << file;
    EXPECT_EQ(a->has_uvs, b->has_uvs) << file;
    EXPECT_EQ(a->object_ids, b->object_ids) << file;
    EXPECT_EQ(a->material_ids, b->material_ids) << file;
    EXPECT_EQ(a->one_sided, b->one_sided) << file;
    ASSERT_EQ(a->objects.size(), b->objects.size());
    for (std::size_t i = 0; i < a->objects.size(); ++i) EXPECT_EQ(a->objects[i].name, b->objects[i].name);
    ASSERT_EQ(a->materials.size(), b->materials.size());
    for (std::size_t i = 0; i < a->materials.size(); ++i) {
      EXPECT_EQ(a->materials[i].texture_file, b->materials[i].texture_file);
      EXPECT_EQ(a->materials[i].diffuse.x, b->materials[i].diffuse.x);
      EXPECT_EQ(a->materials[i].transparency, b->materials[i].transparency);
    }
    EXPECT_EQ(a->lights.size(), b->lights.size());
    EXPECT_EQ(a->viewpoints.size(), b->viewpoints.size());
    EXPECT_EQ(a->source_path, b->source_path);
    ASSERT_EQ(d1.items().size(), d2.items().size()) << file;
    for (std::size_t i = 0; i < d1.items().size(); ++i)
      EXPECT_EQ(formatDiagnostic(d1.items()[i]), formatDiagnostic(d2.items()[i]));
  }
}

TEST(Isolation, ScenesFromTheChildOutliveEachOtherAndCopyLikeVectors) {
  // Several scenes adopted from children at once, freed in any order, copied to the heap.
  std::vector<Scene> kept;
  for (int i = 0; i < 3; ++i) {
    Diagnostics d;
    auto s = loadScene(sourcePath("tests/data/good/two_rooms.wrl"), {}, d);
    ASSERT_TRUE(s) << errorOf(d);
    kept.push_back(std::move(*s));
  }
  Scene copy = kept[1];
  kept.erase(kept.begin());
  kept.pop_back();
  EXPECT_EQ(copy.positions, kept[0].positions);
  copy.positions.push_back(1.0f);  // the copy grows on the heap
  EXPECT_EQ(copy.positions.size(), kept[0].positions.size() + 1);
}

TEST(Isolation, AReaderThatCrashesIsAnErrorNamingTheFileAndTheReader) {
  Hook hook([](const std::string&, SoNode*) { std::abort(); });
  Diagnostics d;
  const std::string file = sourcePath("tests/data/good/one_box.wrl");
  EXPECT_FALSE(loadScene(file, {}, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_EQ(d.firstError()->file, file);
  EXPECT_NE(errorOf(d).find("the VRML reader (Coin3D) crashed reading this file (an abort)"), std::string::npos)
      << errorOf(d);
}

TEST(Isolation, AStackOverflowInTheReaderIsAnError) {
  Hook hook([](const std::string&, SoNode*) { g_depth_sink = recurse(0); });
  Diagnostics d;
  EXPECT_FALSE(loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_NE(errorOf(d).find("crashed reading this file"), std::string::npos) << errorOf(d);
}

TEST(Isolation, AReaderBeyondTheMemoryBudgetIsAnErrorNamingTheBudget) {
#ifdef UNDER_ASAN
  GTEST_SKIP() << "no address-space limit under AddressSanitizer (its shadow memory needs terabytes of it)";
#endif
  Hook hook([](const std::string&, SoNode*) {
    std::vector<std::vector<char>> hog;
    for (;;) hog.emplace_back(64 << 20, 'x');  // touches every page: a real bomb
  });
  setMemoryBudgetBytes(std::uint64_t(256) << 20);
  Diagnostics d;
  EXPECT_FALSE(loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_NE(errorOf(d).find("ran out of memory reading this file"), std::string::npos) << errorOf(d);
  EXPECT_NE(errorOf(d).find("268 MB (raise it with --max-memory"), std::string::npos) << errorOf(d);
}

TEST(Isolation, AReaderThatCrashesOnAFailedAllocationIsOutOfMemoryNotASegmentationFault) {
  // Coin's C code does not throw when malloc fails under the address-space limit: it
  // writes through the null pointer (the 10^9-sphere PROTO bomb was "a segmentation fault").
#ifdef UNDER_ASAN
  GTEST_SKIP() << "no address-space limit under AddressSanitizer";
#endif
  Hook hook([](const std::string&, SoNode*) {
    std::vector<void*> hog;
    for (;;) {
      auto* p = static_cast<volatile char*>(std::malloc(100000));
      for (int k = 0; k < 100000; k += 4096) p[k] = 1;  // null when the limit is reached: SIGSEGV
      hog.push_back(const_cast<char*>(p));
    }
  });
  setMemoryBudgetBytes(std::uint64_t(256) << 20);
  Diagnostics d;
  EXPECT_FALSE(loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_NE(errorOf(d).find("ran out of memory reading this file"), std::string::npos) << errorOf(d);
  EXPECT_NE(errorOf(d).find("--max-memory"), std::string::npos) << errorOf(d);
  EXPECT_EQ(errorOf(d).find("segmentation fault"), std::string::npos) << errorOf(d);
}

TEST(Isolation, AChildThatSaysDoneWithoutAResultIsNamedSoWithoutAStaleErrno) {
  // The reader reports done but writes nothing: the message says so, not whatever errno
  // an earlier call left ("No such file or directory").
  Hook hook([](const std::string&, SoNode*) {
    for (int fd = 3; fd < 1024; ++fd) {
      struct stat st {};
      const int flags = ::fcntl(fd, F_GETFL);
      if (flags < 0 || ::fstat(fd, &st) != 0 || !S_ISFIFO(st.st_mode) || (flags & O_ACCMODE) != O_WRONLY) continue;
      const char k = 'k';
      [[maybe_unused]] const ssize_t w = ::write(fd, &k, 1);  // the done pipe (and any other)
    }
    _exit(0);
  });
  Diagnostics d;
  errno = ENOENT;
  EXPECT_FALSE(loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_NE(errorOf(d).find("could not be read back (the reader wrote nothing)"), std::string::npos) << errorOf(d);
  EXPECT_EQ(errorOf(d).find(std::strerror(ENOENT)), std::string::npos) << errorOf(d);
}

TEST(Isolation, AReaderThatNeverFinishesIsStoppedAtTheLoadTimeout) {
  Hook hook([](const std::string&, SoNode*) {
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
  });
  setLoadTimeoutSeconds(1);
  Diagnostics d;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 30.0) << "the child was not stopped";
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_NE(errorOf(d).find("took longer than 1 s reading this file and was stopped"), std::string::npos)
      << errorOf(d);
  EXPECT_NE(errorOf(d).find("--load-timeout"), std::string::npos);
}

std::string g_pid_file;

TEST(Isolation, TheReaderDoesNotOutliveTourgen) {
  // tourgen killed (or stopped with Ctrl-C) while a reader hangs: the reader goes too.
  const test::ScratchDir scratch("reader_pid");
  g_pid_file = (scratch.dir / "reader.pid").string();
  const pid_t tourgen = ::fork();
  ASSERT_GE(tourgen, 0);
  if (tourgen == 0) {  // stands in for tourgen: loads a model whose reader never finishes
    g_vrml_parsed_hook = [](const std::string&, SoNode*) {
      std::ofstream(g_pid_file) << ::getpid() << "\n";
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    };
    Diagnostics d;
    loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d);
    _exit(0);
  }
  long reader = 0;
  for (int k = 0; k < 200 && reader == 0; ++k) {  // at most 20 s for the reader to start
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::ifstream(g_pid_file) >> reader;
  }
  ::kill(tourgen, SIGKILL);
  int status = 0;
  ::waitpid(tourgen, &status, 0);
  ASSERT_GT(reader, 0) << "the reader never started";
  bool gone = false;
  for (int k = 0; k < 100 && !gone; ++k) {  // at most 10 s
    gone = ::kill(static_cast<pid_t>(reader), 0) != 0;
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!gone) ::kill(static_cast<pid_t>(reader), SIGKILL);
  EXPECT_TRUE(gone) << "reader " << reader << " outlived the process that started it";
}

TEST(Isolation, AnExceptionInTheReaderIsAnInternalErrorNotBadInput) {
  Hook hook([](const std::string&, SoNode*) { throw std::logic_error("a bug of ours"); });
  Diagnostics d;
  try {
    loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a bug of ours"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(d.hasErrors());
}

TEST(Isolation, TheNextLoadAfterAFailedChildWorks) {
  {
    Hook hook([](const std::string&, SoNode*) { std::raise(SIGSEGV); });
    Diagnostics d;
    EXPECT_FALSE(loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d));
    // Under AddressSanitizer (make sanitize) its handler turns the signal into an abort.
    const bool named = errorOf(d).find("crashed reading this file (a segmentation fault)") != std::string::npos ||
                       (kUnderAsan && errorOf(d).find("crashed reading this file (an abort)") != std::string::npos);
    EXPECT_TRUE(named) << errorOf(d);
  }
  Diagnostics d;
  auto s = loadScene(sourcePath("tests/data/good/one_box.wrl"), {}, d);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 12u);
}

}  // namespace
}  // namespace tourgen
