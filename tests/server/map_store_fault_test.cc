// The map store's write protocol under fault injection. This executable
// interposes libc's fsync(), rename() and unlink(): its own definitions win
// over libc's for every call linked into it (the store's included), record
// the calls in order and can make fsync fail; they forward to libc's through
// dlsym(RTLD_NEXT). What is checked: fsync(temporary file) happens before
// rename(temporary -> final), which happens before fsync(directory); a failing
// fsync is an error and leaves no file (and an older version intact).
#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "gtest/gtest.h"
#include "server/map_codec.h"
#include "server/map_store.h"
#include "tests/server/server_test_util.h"

namespace {

struct Event {
  std::string call;  // "fsync", "rename" or "unlink".
  std::string path;  // fsync: the file the descriptor is open on; else the source.
  std::string to;    // rename's destination.
  bool is_dir = false;
};

// What the interposed calls share with the tests.
struct Recorder {
  absl::Mutex mu;
  bool recording = false;
  std::vector<Event> events;
  // fsync on a regular file / on a directory fails with this errno (0: no).
  int fail_file_fsync = 0;
  int fail_dir_fsync = 0;
};

Recorder& Rec() {
  static Recorder* r = new Recorder;
  return *r;
}

template <typename Fn>
Fn Real(const char* name) {
  return reinterpret_cast<Fn>(::dlsym(RTLD_NEXT, name));
}

std::string FdPath(int fd) {
  char buf[4096];
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t n = ::readlink(link.c_str(), buf, sizeof buf - 1);
  return n < 0 ? std::string() : std::string(buf, static_cast<size_t>(n));
}

}  // namespace

extern "C" int fsync(int fd) {
  static auto real = Real<int (*)(int)>("fsync");
  Recorder& r = Rec();
  int fail = 0;
  {
    absl::MutexLock lock(&r.mu);
    if (r.recording) {
      struct stat st;
      const bool is_dir = ::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode);
      r.events.push_back({"fsync", FdPath(fd), "", is_dir});
      fail = is_dir ? r.fail_dir_fsync : r.fail_file_fsync;
    }
  }
  if (fail != 0) {
    errno = fail;
    return -1;
  }
  return real(fd);
}

extern "C" int rename(const char* from, const char* to) noexcept {
  static auto real = Real<int (*)(const char*, const char*)>("rename");
  Recorder& r = Rec();
  {
    absl::MutexLock lock(&r.mu);
    if (r.recording) r.events.push_back({"rename", from, to, false});
  }
  return real(from, to);
}

extern "C" int unlink(const char* path) noexcept {
  static auto real = Real<int (*)(const char*)>("unlink");
  Recorder& r = Rec();
  {
    absl::MutexLock lock(&r.mu);
    if (r.recording) r.events.push_back({"unlink", path, "", false});
  }
  return real(path);
}

namespace dpnav::server {
namespace {

namespace fs = std::filesystem;

// Starts recording with the given failures; stops and returns the events.
class Recording {
 public:
  explicit Recording(int fail_file_fsync = 0, int fail_dir_fsync = 0) {
    Recorder& r = Rec();
    absl::MutexLock lock(&r.mu);
    r.events.clear();
    r.fail_file_fsync = fail_file_fsync;
    r.fail_dir_fsync = fail_dir_fsync;
    r.recording = true;
  }
  ~Recording() { Stop(); }
  std::vector<Event> Stop() {
    Recorder& r = Rec();
    absl::MutexLock lock(&r.mu);
    r.recording = false;
    r.fail_file_fsync = 0;
    r.fail_dir_fsync = 0;
    return r.events;
  }
};

StoredMap Stored(const v1::Map& m) {
  auto c = DecodeRegistration(m, v1::PrepareOptions(), MapLimits{});
  EXPECT_TRUE(c.ok()) << c.status();
  StoredMap s;
  s.id = c->id;
  s.source = c->source;
  s.options = c->options;
  s.map = c->map;
  s.registered_unix_ms = 42;
  return s;
}

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

int IndexOf(const std::vector<Event>& events, const std::function<bool(const Event&)>& match) {
  for (size_t k = 0; k < events.size(); ++k) {
    if (match(events[k])) return static_cast<int>(k);
  }
  return -1;
}

std::string Describe(const std::vector<Event>& events) {
  std::string out;
  for (const Event& e : events)
    out += e.call + "(" + e.path + (e.to.empty() ? "" : " -> " + e.to) + ") ";
  return out;
}

TEST(MapStoreFaults, PutSyncsTheFileThenRenamesThenSyncsTheDirectory) {
  const std::string dir = fs::canonical(testing::TempDir("fault_order")).string();
  auto store = MapStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  const StoredMap a = Stored(testing::RectWorldMap());
  Recording recording;
  ASSERT_TRUE((*store)->Put(a).ok());
  const std::vector<Event> events = recording.Stop();
  const std::string final_path = (*store)->PathOf(a.id);

  const int renamed =
      IndexOf(events, [&](const Event& e) { return e.call == "rename" && e.to == final_path; });
  ASSERT_GE(renamed, 0) << Describe(events);
  const std::string tmp = events[renamed].path;
  EXPECT_NE(tmp, final_path);
  EXPECT_EQ(fs::path(tmp).parent_path(), fs::path(dir))
      << "the temporary is in the store's directory";
  const int file_synced = IndexOf(
      events, [&](const Event& e) { return e.call == "fsync" && !e.is_dir && e.path == tmp; });
  ASSERT_GE(file_synced, 0) << "the temporary file is never fsynced: " << Describe(events);
  EXPECT_LT(file_synced, renamed) << Describe(events);
  int dir_synced = -1;
  for (size_t k = static_cast<size_t>(renamed) + 1; k < events.size(); ++k) {
    if (events[k].call == "fsync" && events[k].is_dir && events[k].path == dir) {
      dir_synced = static_cast<int>(k);
    }
  }
  EXPECT_GT(dir_synced, renamed) << "no fsync of the directory after the rename: "
                                 << Describe(events);
  EXPECT_EQ(Entries(dir), std::vector<std::string>{a.id + ".dpmap"});
}

TEST(MapStoreFaults, RemoveSyncsTheDirectoryAfterTheUnlink) {
  const std::string dir = fs::canonical(testing::TempDir("fault_remove")).string();
  auto store = MapStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  const StoredMap a = Stored(testing::GridMap());
  ASSERT_TRUE((*store)->Put(a).ok());
  Recording recording;
  ASSERT_TRUE((*store)->Remove(a.id).ok());
  const std::vector<Event> events = recording.Stop();
  const int unlinked = IndexOf(events, [&](const Event& e) {
    return e.call == "unlink" && e.path == (*store)->PathOf(a.id);
  });
  ASSERT_GE(unlinked, 0) << Describe(events);
  const int dir_synced = IndexOf(
      events, [&](const Event& e) { return e.call == "fsync" && e.is_dir && e.path == dir; });
  EXPECT_GT(dir_synced, unlinked) << Describe(events);
}

TEST(MapStoreFaults, AFailingFileFsyncIsAnErrorAndLeavesNoFile) {
  const std::string dir = testing::TempDir("fault_fsync");
  auto store = MapStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  const StoredMap a = Stored(testing::RectWorldMap());
  {
    Recording recording(/*fail_file_fsync=*/EIO);
    const absl::Status s = (*store)->Put(a);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("fsync"), std::string::npos) << s;
    const std::vector<Event> events = recording.Stop();
    EXPECT_EQ(IndexOf(events, [](const Event& e) { return e.call == "rename"; }), -1)
        << "renamed into place although the data was not durable: " << Describe(events);
  }
  EXPECT_TRUE(Entries(dir).empty()) << "left " << Entries(dir).size() << " files";
  EXPECT_FALSE((*store)->Contains(a.id));

  // Replacing: a failed write keeps the older version whole.
  StoredMap first = a;
  ASSERT_TRUE((*store)->Put(first).ok());
  StoredMap second = a;
  second.registered_unix_ms = 4242;
  {
    Recording recording(/*fail_file_fsync=*/ENOSPC);
    const absl::Status s = (*store)->Put(second);
    EXPECT_TRUE(absl::IsResourceExhausted(s)) << s;
  }
  auto back = (*store)->Get(a.id);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->registered_unix_ms, 42);
  EXPECT_EQ(Entries(dir), std::vector<std::string>{a.id + ".dpmap"});
}

TEST(MapStoreFaults, AFailingDirectoryFsyncIsAnError) {
  const std::string dir = testing::TempDir("fault_dirsync");
  auto store = MapStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  const StoredMap a = Stored(testing::GridMap());
  Recording recording(/*fail_file_fsync=*/0, /*fail_dir_fsync=*/EIO);
  const absl::Status s = (*store)->Put(a);
  EXPECT_FALSE(s.ok()) << "the rename is not durable until the directory is synced";
  EXPECT_NE(std::string(s.message()).find("fsync directory"), std::string::npos) << s;
  // No temporary is left behind.
  for (const std::string& name : Entries(dir)) EXPECT_EQ(fs::path(name).extension(), ".dpmap");
}

}  // namespace
}  // namespace dpnav::server
