#include "mesh/import_child.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <string>
#include <vector>

#include "core/errors.h"

namespace graspcue::mesh::detail {
namespace {

// AddressSanitizer reserves terabytes of shadow memory and reacts to a failed mmap with a slow
// report of its own, so under it only the parent's resident-memory guard limits memory.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kLimitAddressSpace = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kLimitAddressSpace = false;
#else
constexpr bool kLimitAddressSpace = true;
#endif
#else
constexpr bool kLimitAddressSpace = true;
#endif

constexpr uint64_t kMagic = 0x4855534d45555347ULL;  // "GSUEMSUH": graspcue mesh soup
constexpr uint32_t kStatusOk = 0;
constexpr uint32_t kStatusError = 1;
constexpr size_t kMaxMessageBytes = 400;

// The child's first words: its resident memory before importing, the base of the memory guard.
constexpr uint64_t kHelloMagic = 0x4f4c4c45484d5347ULL;
struct WireHello {
  uint64_t magic = kHelloMagic;
  uint64_t resident_bytes = 0;
};

struct WireHeader {
  uint64_t magic = kMagic;
  uint32_t status = kStatusOk;
  uint32_t reserved = 0;
  uint64_t vertices = 0;
  uint64_t triangles = 0;
  uint64_t payload_bytes = 0;
};

// Raw vertex counts before welding: STL repeats every corner, so up to 3 per face.
size_t raw_vertex_limit(const MeshLimits& limits) {
  return std::max(limits.max_vertices, 3 * limits.max_faces);
}

long page_bytes() { return ::sysconf(_SC_PAGESIZE); }

// Field `field` (0: total size, 1: resident) of /proc/PID/statm in bytes; 0 when unreadable.
size_t statm_bytes(pid_t pid, int field) {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/%d/statm", static_cast<int>(pid));
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char text[256];
  const ssize_t n = ::read(fd, text, sizeof text - 1);
  ::close(fd);
  if (n <= 0) return 0;
  text[n] = '\0';
  unsigned long size = 0, resident = 0;
  if (std::sscanf(text, "%lu %lu", &size, &resident) != 2) return 0;
  return static_cast<size_t>(field == 0 ? size : resident) * static_cast<size_t>(page_bytes());
}

// ---- child side (a fresh process): assimp, arithmetic, write() and _exit() ----

bool write_all(int fd, const void* data, size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    bytes -= static_cast<size_t>(n);
  }
  return true;
}

[[noreturn]] void child_fail(int fd, const std::string& message) {
  WireHeader h;
  h.status = kStatusError;
  h.payload_bytes = std::min(message.size(), kMaxMessageBytes);
  write_all(fd, &h, sizeof h);
  write_all(fd, message.data(), h.payload_bytes);
  ::_exit(0);
}

// Misbehaviours a broken importer could show, for the tests of the parent's containment
// (GRASPCUE_TEST_MESH_CHILD=crash|hang|spin|garbage|huge|short|chatty, inherited by the child).
enum class TestFault { kNone, kCrash, kHang, kSpin, kGarbage, kHugeHeader, kShort, kChatty };

TestFault test_fault_from_env() {
  const char* v = std::getenv("GRASPCUE_TEST_MESH_CHILD");
  if (v == nullptr) return TestFault::kNone;
  const std::string s(v);
  if (s == "crash") return TestFault::kCrash;
  if (s == "hang") return TestFault::kHang;
  if (s == "spin") return TestFault::kSpin;
  if (s == "garbage") return TestFault::kGarbage;
  if (s == "huge") return TestFault::kHugeHeader;
  if (s == "short") return TestFault::kShort;
  if (s == "chatty") return TestFault::kChatty;
  return TestFault::kNone;
}

[[noreturn]] void misbehave(int fd, TestFault fault) {
  WireHeader h;
  switch (fault) {
    case TestFault::kCrash:
      ::raise(SIGSEGV);
      break;
    case TestFault::kHang:
      for (;;) ::pause();
    case TestFault::kSpin:
      for (volatile uint64_t i = 0;; i = i + 1) {
      }
    case TestFault::kGarbage: {
      const char junk[64] = "this is not a reply";
      write_all(fd, junk, sizeof junk);
      break;
    }
    case TestFault::kHugeHeader:
      h.vertices = 1ull << 40;
      h.triangles = 1;
      h.payload_bytes = h.vertices * 24 + 12;
      write_all(fd, &h, sizeof h);
      break;
    case TestFault::kShort:  // announces a box, sends half of it, exits cleanly
      h.vertices = 8;
      h.triangles = 12;
      h.payload_bytes = 8 * 24 + 12 * 12;
      write_all(fd, &h, sizeof h);
      write_all(fd, std::string(100, '\0').data(), 100);
      break;
    case TestFault::kChatty: {  // an empty reply followed by more than announced
      h.vertices = 0;
      h.triangles = 0;
      h.payload_bytes = 0;
      write_all(fd, &h, sizeof h);
      write_all(fd, "more", 4);
      break;
    }
    case TestFault::kNone:
      break;
  }
  ::_exit(0);
}

// Entry of the import process: a fresh exec of this very executable (see import_in_child), so it
// inherits no locks, threads or allocator state of the parent. It runs from an ELF constructor
// before main() and never returns. Its reply pipe is descriptor 3, its stdio is /dev/null.
[[noreturn]] void child_main(const char* path, const MeshLimits& limits, pid_t parent,
                             TestFault fault) {
  // Die with the parent (and do not outlive one that died before this line).
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(5);
  ::signal(SIGPIPE, SIG_DFL);
  const int fd = 3;
  if (::close_range(4, ~0U, 0) != 0) {
    for (int i = 4; i < 1024; ++i) ::close(i);
  }

  struct rlimit lim;
  // Memory: growth over what the fresh process has mapped (its shared libraries count there).
  if (kLimitAddressSpace && limits.memory_limit_bytes > 0) {
    lim.rlim_cur = lim.rlim_max = statm_bytes(::getpid(), 0) + limits.memory_limit_bytes;
    ::setrlimit(RLIMIT_AS, &lim);
  }
  lim.rlim_cur = static_cast<rlim_t>(std::max(1, limits.timeout_s));
  lim.rlim_max = lim.rlim_cur + 1;
  ::setrlimit(RLIMIT_CPU, &lim);
  lim.rlim_cur = lim.rlim_max = 0;
  ::setrlimit(RLIMIT_CORE, &lim);
  ::setrlimit(RLIMIT_FSIZE, &lim);  // the importer has no business writing files
  WireHello hello;
  hello.resident_bytes = statm_bytes(::getpid(), 1);
  if (!write_all(fd, &hello, sizeof hello)) ::_exit(4);
  if (fault != TestFault::kNone) misbehave(fd, fault);

  try {
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType |
                                                       aiProcess_PreTransformVertices |
                                                       aiProcess_ValidateDataStructure);
    if (scene == nullptr) {
      const std::string error = importer.GetErrorString();
      // assimp turns an allocation failure into an error string of its own.
      if (error.find("bad_alloc") != std::string::npos) throw std::bad_alloc();
      child_fail(fd, "assimp cannot read it: " + error);
    }
    uint64_t vertices = 0, triangles = 0;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[m];
      vertices += mesh->mNumVertices;
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) triangles += mesh->mFaces[f].mNumIndices == 3;
    }
    if (vertices > raw_vertex_limit(limits)) {
      child_fail(fd, std::to_string(vertices) + " vertices, over the limit of " +
                         std::to_string(raw_vertex_limit(limits)));
    }
    if (triangles > limits.max_faces) {
      child_fail(fd, std::to_string(triangles) + " triangles, over the limit of " +
                         std::to_string(limits.max_faces));
    }
    std::vector<double> xyz;
    std::vector<uint32_t> indices;
    xyz.reserve(3 * vertices);
    indices.reserve(3 * triangles);
    uint32_t offset = 0;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[m];
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        xyz.push_back(mesh->mVertices[v].x);
        xyz.push_back(mesh->mVertices[v].y);
        xyz.push_back(mesh->mVertices[v].z);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;
        for (int k = 0; k < 3; ++k) {
          // An index outside its own mesh could land in the next one once offset: mark it
          // UINT32_MAX instead, which the parent's range check rejects.
          indices.push_back(face.mIndices[k] < mesh->mNumVertices ? offset + face.mIndices[k]
                                                                  : UINT32_MAX);
        }
      }
      offset += mesh->mNumVertices;
    }
    WireHeader h;
    h.vertices = vertices;
    h.triangles = triangles;
    h.payload_bytes = vertices * 3 * sizeof(double) + triangles * 3 * sizeof(uint32_t);
    if (!write_all(fd, &h, sizeof h) || !write_all(fd, xyz.data(), xyz.size() * sizeof(double)) ||
        !write_all(fd, indices.data(), indices.size() * sizeof(uint32_t))) {
      ::_exit(4);
    }
    ::_exit(0);
  } catch (const std::bad_alloc&) {
    child_fail(fd, "out of memory while importing (limit " +
                       std::to_string(limits.memory_limit_bytes >> 20) + " MiB)");
  } catch (const std::exception& e) {
    child_fail(fd, std::string("assimp failed: ") + e.what());
  } catch (...) {
    child_fail(fd, "assimp failed with an unknown exception");
  }
}

constexpr const char* kChildFlag = "--graspcue-internal-mesh-import-child-v1";

// Parses a decimal argument of the import process; any problem ends it (the parent reports an
// incomplete reply, which cannot happen unless someone runs the flag by hand).
uint64_t child_number(const char* text) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0') ::_exit(6);
  return v;
}

// Runs before main() (and before this executable's other static initialisers) in every program
// that links the mesh loader; only the import process, started with kChildFlag, stops here.
// glibc passes argc/argv/envp to ELF constructors.
__attribute__((constructor(101))) void mesh_import_child_entry(int argc, char** argv, char**) {
  if (argc != 8 || std::strcmp(argv[1], kChildFlag) != 0) return;
  MeshLimits limits;
  limits.timeout_s = static_cast<int>(std::min<uint64_t>(child_number(argv[3]), 86400));
  limits.memory_limit_bytes = child_number(argv[4]);
  limits.max_vertices = child_number(argv[5]);
  limits.max_faces = child_number(argv[6]);
  const pid_t parent = static_cast<pid_t>(child_number(argv[7]));
  child_main(argv[2], limits, parent, test_fault_from_env());
}

// ---- parent side ----

// Kills and reaps the child on every way out of import_in_child.
class ChildGuard {
 public:
  ChildGuard(pid_t pid, int fd) : pid_(pid), fd_(fd) {}
  ~ChildGuard() {
    if (fd_ >= 0) ::close(fd_);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
  ChildGuard(const ChildGuard&) = delete;
  ChildGuard& operator=(const ChildGuard&) = delete;
  void reaped() { pid_ = -1; }

 private:
  pid_t pid_;
  int fd_;
};

std::string one_line(std::string s) {
  for (char& c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

RawSoup failure(std::string problem) {
  RawSoup r;
  r.problem = std::move(problem);
  return r;
}

}  // namespace

RawSoup import_in_child(const std::string& path, const MeshLimits& limits) {
  // One import at a time (descriptors are CLOEXEC and the child closes all but its own, so this
  // only keeps resource use bounded).
  static std::mutex import_mutex;
  std::lock_guard<std::mutex> lock(import_mutex);

  // Everything the child needs is prepared before it starts: posix_spawn starts it with
  // vfork semantics straight into execve, so no code of this process runs in the child and the
  // parent's other threads (and their locks) do not matter.
  const std::vector<std::string> args = {"graspcue-mesh-import",
                                         kChildFlag,
                                         path,
                                         std::to_string(limits.timeout_s),
                                         std::to_string(limits.memory_limit_bytes),
                                         std::to_string(limits.max_vertices),
                                         std::to_string(limits.max_faces),
                                         std::to_string(::getpid())};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw RunFailure("cannot create a pipe for the mesh import: " + std::string(strerror(errno)));
  }
  // The write end must not already be descriptor 3 (a dup2 onto itself would keep CLOEXEC).
  const int write_fd = ::fcntl(fds[1], F_DUPFD_CLOEXEC, 10);
  ::close(fds[1]);
  if (write_fd < 0) {
    ::close(fds[0]);
    throw RunFailure("cannot create a pipe for the mesh import: " + std::string(strerror(errno)));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, write_fd, 3);
  pid_t pid = -1;
  const int err = ::posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(write_fd);
  if (err != 0) {
    ::close(fds[0]);
    throw RunFailure("cannot start the mesh import process: " + std::string(strerror(err)));
  }
  ChildGuard guard(pid, fds[0]);
  ::fcntl(fds[0], F_SETFL, ::fcntl(fds[0], F_GETFL) | O_NONBLOCK);

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::seconds(std::max(1, limits.timeout_s));
  WireHeader header;
  WireHello hello;
  size_t hello_got = 0;
  size_t header_got = 0;
  std::vector<unsigned char> payload;
  size_t payload_got = 0;
  bool eof = false;
  const std::string timeout_problem =
      "import did not finish within " + std::to_string(limits.timeout_s) + " s (killed)";

  while (!eof) {
    const auto now = Clock::now();
    if (now >= deadline) return failure(timeout_problem);
    const auto left_ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    struct pollfd pfd = {fds[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(50, left_ms + 1)));
    if (ready < 0 && errno != EINTR) return failure("cannot wait for the import process");
    // Drain what is there.
    for (;;) {
      unsigned char* dst;
      size_t room;
      if (hello_got < sizeof hello) {
        dst = reinterpret_cast<unsigned char*>(&hello) + hello_got;
        room = sizeof hello - hello_got;
      } else if (header_got < sizeof header) {
        dst = reinterpret_cast<unsigned char*>(&header) + header_got;
        room = sizeof header - header_got;
      } else if (payload_got < payload.size()) {
        dst = payload.data() + payload_got;
        room = payload.size() - payload_got;
      } else {
        // Everything announced has arrived: anything more is a protocol violation.
        unsigned char extra;
        const ssize_t n = ::read(fds[0], &extra, 1);
        if (n > 0) return failure("the import process sent more data than it announced");
        if (n == 0) eof = true;
        break;
      }
      const ssize_t n = ::read(fds[0], dst, room);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        return failure("cannot read from the import process");
      }
      if (n == 0) {
        eof = true;
        break;
      }
      if (hello_got < sizeof hello) {
        hello_got += static_cast<size_t>(n);
        if (hello_got == sizeof hello && hello.magic != kHelloMagic) {
          return failure("the import process sent a malformed reply");
        }
      } else if (header_got < sizeof header) {
        header_got += static_cast<size_t>(n);
        if (header_got == sizeof header) {
          // Check the size header before allocating anything it asks for.
          bool sane = header.magic == kMagic;
          if (sane && header.status == kStatusError) {
            sane = header.payload_bytes <= kMaxMessageBytes;
          } else if (sane && header.status == kStatusOk) {
            sane = header.vertices <= raw_vertex_limit(limits) &&
                   header.triangles <= limits.max_faces &&
                   header.payload_bytes == header.vertices * 3 * sizeof(double) +
                                               header.triangles * 3 * sizeof(uint32_t);
          } else {
            sane = false;
          }
          if (!sane) return failure("the import process sent a malformed reply");
          payload.resize(header.payload_bytes);
        }
      } else {
        payload_got += static_cast<size_t>(n);
      }
    }
    // Memory guard that also works where RLIMIT_AS cannot (sanitizers): the child's resident
    // growth since it said hello.
    const size_t resident = statm_bytes(pid, 1);
    if (limits.memory_limit_bytes > 0 && hello_got == sizeof hello &&
        resident > hello.resident_bytes + limits.memory_limit_bytes) {
      return failure("import exceeded the memory limit of " +
                     std::to_string(limits.memory_limit_bytes >> 20) + " MiB (killed)");
    }
  }

  // The reply is complete or the child died; collect its exit status (within the deadline).
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) return failure("cannot collect the import process");
    if (Clock::now() >= deadline) return failure(timeout_problem);
    ::usleep(2000);
  }
  guard.reaped();

  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGXCPU || sig == SIGKILL) {
      return failure("import exceeded the CPU time limit of " + std::to_string(limits.timeout_s) +
                     " s or another resource limit (signal " + std::to_string(sig) + ")");
    }
    const char* name = ::sigabbrev_np(sig);
    return failure("the importer crashed on this file (signal " + std::to_string(sig) +
                   (name ? std::string(", SIG") + name : std::string()) + ")");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return failure("the import process failed on this file (exit status " +
                   std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
  if (header_got < sizeof header || payload_got < payload.size()) {
    return failure("the import process ended without a complete reply");
  }
  if (header.status == kStatusError) {
    return failure(one_line(std::string(payload.begin(), payload.end())));
  }
  RawSoup soup;
  soup.ok = true;
  soup.xyz.resize(header.vertices * 3);
  soup.indices.resize(header.triangles * 3);
  if (!soup.xyz.empty()) {
    std::memcpy(soup.xyz.data(), payload.data(), soup.xyz.size() * sizeof(double));
  }
  if (!soup.indices.empty()) {
    std::memcpy(soup.indices.data(), payload.data() + soup.xyz.size() * sizeof(double),
                soup.indices.size() * sizeof(uint32_t));
  }
  return soup;
}

}  // namespace graspcue::mesh::detail
