#include "mesh/import_child.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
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

// ---- child side: only assimp, arithmetic, write() and _exit() ----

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

// Runs in the forked child. The parent may have other threads, so the child touches no lock the
// parent's threads could hold besides malloc's (which glibc's fork resets), and never returns.
// Misbehaviours a broken importer could show, for the tests of the parent's containment
// (GRASPCUE_TEST_MESH_CHILD=crash|hang|spin|garbage|huge|short|chatty); read before the fork.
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

[[noreturn]] void child_main(int pipe_fd, const char* path, const MeshLimits& limits,
                             size_t address_space_at_fork, TestFault fault) {
  // Die with the parent; nothing of the parent's I/O is inherited except the reply pipe.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  ::signal(SIGPIPE, SIG_DFL);
  int fd = ::fcntl(pipe_fd, F_DUPFD, 10);
  const int null_fd = ::open("/dev/null", O_RDWR);
  if (fd < 0 || null_fd < 0) ::_exit(3);
  ::dup2(null_fd, 0);
  ::dup2(null_fd, 1);
  ::dup2(null_fd, 2);
  ::dup2(fd, 3);
  fd = 3;
  if (::close_range(4, ~0U, 0) != 0) {
    for (int i = 4; i < 1024; ++i) ::close(i);
  }

  struct rlimit lim;
  // Memory: growth over what the fork inherited (the parent's threads and mappings count there).
  if (kLimitAddressSpace && limits.memory_limit_bytes > 0) {
    lim.rlim_cur = lim.rlim_max = address_space_at_fork + limits.memory_limit_bytes;
    ::setrlimit(RLIMIT_AS, &lim);
  }
  lim.rlim_cur = static_cast<rlim_t>(std::max(1, limits.timeout_s));
  lim.rlim_max = lim.rlim_cur + 1;
  ::setrlimit(RLIMIT_CPU, &lim);
  lim.rlim_cur = lim.rlim_max = 0;
  ::setrlimit(RLIMIT_CORE, &lim);
  ::setrlimit(RLIMIT_FSIZE, &lim);  // the importer has no business writing files
  if (fault != TestFault::kNone) misbehave(fd, fault);

  try {
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType |
                                                       aiProcess_PreTransformVertices |
                                                       aiProcess_ValidateDataStructure);
    if (scene == nullptr) {
      child_fail(fd, std::string("assimp cannot read it: ") + importer.GetErrorString());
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
  // One import at a time: a second concurrent fork would inherit this one's pipe and hold its
  // end-of-file back (the child also closes every inherited descriptor, so this is belt and
  // braces).
  static std::mutex import_mutex;
  std::lock_guard<std::mutex> lock(import_mutex);

  const TestFault fault = test_fault_from_env();
  const size_t address_space = statm_bytes(::getpid(), 0);
  const size_t resident_at_fork = statm_bytes(::getpid(), 1);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw RunFailure("cannot create a pipe for the mesh import: " + std::string(strerror(errno)));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw RunFailure("cannot start the mesh import process: " + std::string(strerror(err)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], path.c_str(), limits, address_space, fault);
  }
  ::close(fds[1]);
  ChildGuard guard(pid, fds[0]);
  ::fcntl(fds[0], F_SETFL, ::fcntl(fds[0], F_GETFL) | O_NONBLOCK);

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::seconds(std::max(1, limits.timeout_s));
  WireHeader header;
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
      if (header_got < sizeof header) {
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
      if (header_got < sizeof header) {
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
    // Memory guard that also works where RLIMIT_AS cannot (sanitizers): resident growth.
    const size_t resident = statm_bytes(pid, 1);
    if (limits.memory_limit_bytes > 0 && resident > resident_at_fork + limits.memory_limit_bytes) {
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
