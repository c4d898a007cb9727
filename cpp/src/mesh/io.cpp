// Mesh file dispatch by extension, atomic writes and the helpers shared by the format files.
#include "lisse/mesh/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "io_common.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"

namespace lisse::io {
namespace detail {

void fail(const std::string& name, size_t line, const std::string& what) {
  if (line == 0) throw IoError(name + ": " + what);
  throw IoError(name + ":" + std::to_string(line) + ": " + what);
}

/// What a path that is neither a regular file nor a folder is, for messages.
static const char* specialKind(mode_t mode) {
  return S_ISCHR(mode)    ? "a character device"
         : S_ISBLK(mode)  ? "a block device"
         : S_ISFIFO(mode) ? "a FIFO"
         : S_ISSOCK(mode) ? "a socket"
                          : "not a regular file";
}

std::string readFile(const std::string& path) {
  // Opened without blocking and examined before any read: a FIFO waited forever in open() for
  // a writer, /dev/zero or /dev/urandom filled memory (lisse.read refuses them by name first;
  // this is the same check at the open itself, for C++ callers and a path swapped in between).
  int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot open '" + path + "': " + std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw IoError("cannot read '" + path + "': " + specialKind(st.st_mode) +
                  ", not a regular file");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::FILE* f = ::fdopen(fd, "rb");
  if (!f) {
    int err = errno;
    ::close(fd);
    throw IoError("cannot open '" + path + "': " + std::strerror(err));
  }
  std::string bytes;
  // The whole file is held in memory: its size is a request like any other (regular files
  // only: a directory has no meaningful size).
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    try {
      core::checkMemory(static_cast<int64_t>(st.st_size), "reading '" + path + "'", "");
    } catch (...) {
      std::fclose(f);
      throw;
    }
    bytes.reserve(static_cast<size_t>(st.st_size));
  }
  // progress= counts bytes read, then bytes parsed (LineReader); Ctrl-C is polled per block.
  core::progressAddTotal(static_cast<int64_t>(bytes.capacity()));
  char buf[1 << 16];
  size_t n;
  // Reading stops 64 MiB past the size the file said it has: /proc/self/pagemap (behind a
  // mesh name, a "regular file" of size 0) gave bytes until memory ran out (std::bad_alloc
  // after 4 GB in 4.7 s under a 4 GB cap; without one, the machine's memory).
  const size_t said = S_ISREG(st.st_mode) ? static_cast<size_t>(st.st_size) : 0;
  constexpr size_t kBeyond = size_t(64) << 20;
  try {
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
      bytes.append(buf, n);
      if (bytes.size() > said + kBeyond)
        throw IoError("cannot read '" + path + "': it gives more than the " +
                      std::to_string(said) + " bytes its size says, without end (a /proc or " +
                      "/sys file, or one still being written?)");
      core::pollInterrupt();
      core::progressAdvance(static_cast<int64_t>(n));
    }
  } catch (...) {
    std::fclose(f);
    throw;
  }
  // fopen succeeds on a directory; the read then fails (EISDIR), so check ferror too.
  bool bad = std::ferror(f);
  int err = errno;
  std::fclose(f);
  if (bad) throw IoError("cannot read '" + path + "': " + std::strerror(err));
  return bytes;
}

void Warnings::once(const std::string& key, const std::string& msg) {
  if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) return;
  keys_.push_back(key);
  if (out_) out_->push_back(msg);
}

std::string_view LineReader::rawLine() {
  size_t end = text_.find('\n', pos_);
  if (end == std::string_view::npos) end = text_.size();
  std::string_view line = text_.substr(pos_, end - pos_);
  pos_ = end < text_.size() ? end + 1 : end;
  ++nextLine_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

bool LineReader::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  if ((nextLine_ & 0xfff) == 0) {  // every 4096 lines: Ctrl-C and progress= (bytes parsed)
    core::pollInterrupt();
    if (core::Progress* p = core::currentProgress()) {
      if (reported_ == 0) p->addTotal(static_cast<int64_t>(text_.size()));
      p->advance(static_cast<int64_t>(pos_ - reported_));
      reported_ = pos_;
    }
  }
  lineNo_ = nextLine_;
  line = rawLine();
  if (!continuation_ || line.empty() || line.back() != '\\') return true;
  // A trailing backslash joins the next physical line; the backslash acts as a separator.
  joined_.assign(line.data(), line.size() - 1);
  while (pos_ < text_.size()) {
    std::string_view more = rawLine();
    joined_ += ' ';
    if (!more.empty() && more.back() == '\\') {
      joined_.append(more.data(), more.size() - 1);
    } else {
      joined_.append(more.data(), more.size());
      break;
    }
  }
  line = joined_;
  return true;
}

void splitWords(std::string_view line, std::vector<std::string_view>& words) {
  words.clear();
  size_t i = 0, n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' ||
                     line[i] == '\v'))
      ++i;
    size_t start = i;
    while (i < n && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' ||
                      line[i] == '\v'))
      ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
}

bool parseDouble(std::string_view w, double& value) {
  // from_chars rejects a leading '+', which files do contain.
  if (w.size() > 1 && w[0] == '+' && w[1] != '-') w.remove_prefix(1);
  if (w.empty()) return false;
  auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), value);
  return ec == std::errc() && end == w.data() + w.size();
}

bool parseInt(std::string_view w, int64_t& value) {
  if (w.size() > 1 && w[0] == '+' && w[1] != '-') w.remove_prefix(1);
  if (w.empty()) return false;
  auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), value);
  return ec == std::errc() && end == w.data() + w.size();
}

double finiteNumber(std::string_view word, const std::string& name, size_t line,
                    const char* what) {
  double v;
  if (!parseDouble(word, v)) fail(name, line, std::string("bad ") + what + " '" +
                                                   std::string(word) + "' (not a number)");
  if (!std::isfinite(v))
    fail(name, line, std::string(what) + " '" + std::string(word) + "' is not finite");
  return v;
}

int64_t integer(std::string_view word, const std::string& name, size_t line, const char* what) {
  int64_t v;
  if (!parseInt(word, v)) fail(name, line, std::string("bad ") + what + " '" +
                                                std::string(word) + "' (not an integer)");
  return v;
}

void appendDouble(std::string& out, double value) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, res.ptr);
}

void appendAsciiPointsAndFaces(const MeshData& d, std::string& out) {
  for (size_t i = 0; i < d.points.size(); i += 3) {
    if ((i & 0x3ffff) == 0) core::pollInterrupt();  // Ctrl-C while formatting (nothing written yet)
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      appendDouble(out, d.points[i + k]);
    }
    out += '\n';
  }
  size_t c = 0;
  for (int32_t n : d.faceSizes) {
    if ((c & 0xffff) < static_cast<size_t>(n)) core::pollInterrupt();  // about every 64K corners
    out += std::to_string(n);
    for (int32_t k = 0; k < n; ++k) out += ' ' + std::to_string(d.faceVertices[c++]);
    out += '\n';
  }
}

void validate(const MeshData& d, const std::string& name) {
  auto bad = [&](const std::string& what) { throw std::invalid_argument(name + ": " + what); };
  if (d.points.size() % 3) bad("points size " + std::to_string(d.points.size()) +
                               " is not a multiple of 3");
  for (double x : d.points)
    if (!std::isfinite(x)) bad("points contain a non-finite value");
  const int64_t nv = static_cast<int64_t>(d.points.size() / 3);
  const int64_t nf = static_cast<int64_t>(d.faceSizes.size());
  size_t total = 0;
  for (int64_t f = 0; f < nf; ++f) {
    if (d.faceSizes[f] < 3) bad("face " + std::to_string(f) + " has fewer than 3 vertices");
    total += static_cast<size_t>(d.faceSizes[f]);
  }
  if (total != d.faceVertices.size())
    bad("faceVertices size " + std::to_string(d.faceVertices.size()) +
        " != sum(faceSizes) " + std::to_string(total));
  auto checkRange = [&](const std::vector<int32_t>& idx, int64_t n, const char* what) {
    for (int32_t i : idx)
      if (i < 0 || i >= n)
        bad(std::string(what) + " index " + std::to_string(i) + " out of range [0, " +
            std::to_string(n) + ")");
  };
  auto checkFinite = [&](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x)) bad(std::string(what) + " contains a non-finite value");
  };
  checkRange(d.faceVertices, nv, "face vertex");
  if (d.creaseVertices.size() != 2 * d.creaseSharpness.size())
    bad("creaseVertices size must be 2 * creaseSharpness size");
  checkRange(d.creaseVertices, nv, "crease vertex");
  checkFinite(d.creaseSharpness, "creaseSharpness");
  if (d.cornerVertices.size() != d.cornerSharpness.size())
    bad("cornerVertices and cornerSharpness sizes differ");
  checkRange(d.cornerVertices, nv, "corner vertex");
  checkFinite(d.cornerSharpness, "cornerSharpness");
  checkRange(d.holeFaces, nf, "hole face");
  if (d.uvWidth < 1) bad("uvWidth must be >= 1");
  if (d.uvValues.size() % static_cast<size_t>(d.uvWidth))
    bad("uvValues size is not a multiple of uvWidth");
  checkFinite(d.uvValues, "uvValues");
  if (!d.uvIndices.empty() && d.uvIndices.size() != d.faceVertices.size())
    bad("uvIndices must be empty or one per face corner");
  checkRange(d.uvIndices, static_cast<int64_t>(d.uvValues.size() / d.uvWidth), "uv");
}

}  // namespace detail

namespace {

enum class Format { Obj, Off, Ply, Stl };

Format formatOf(const std::string& path) {
  size_t dot = path.find_last_of('.');
  size_t slash = path.find_last_of('/');
  std::string ext;
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
    ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return Format::Obj;
  if (ext == ".off") return Format::Off;
  if (ext == ".ply") return Format::Ply;
  if (ext == ".stl") return Format::Stl;
  throw IoError(path + ": unknown mesh file extension '" + ext +
                "' (accepted: .obj, .off, .ply, .stl)");
}

/// A new file beside path, `.lisse-<pid>-<n>.tmp`, created exclusively (O_EXCL, mode 0666 less
/// the umask, as fopen makes it). Was `<path>.tmp-<pid>`: two threads writing one path shared
/// it (one truncated what the other wrote), and a name within 10 bytes of NAME_MAX could not
/// be written at all (ENAMETOOLONG for the temporary name, reported for the path).
std::FILE* createTemporary(const std::string& path, std::string& tmp) {
  static std::atomic<unsigned long> counter{0};
  const size_t slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  for (int attempt = 0; attempt < 100; ++attempt) {
    tmp = folder + ".lisse-" + std::to_string(static_cast<long>(::getpid())) + "-" +
          std::to_string(counter++) + ".tmp";
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno == EEXIST) continue;  // left by an earlier process of this pid
    if (fd < 0) break;
    if (std::FILE* f = ::fdopen(fd, "wb")) return f;
    int err = errno;
    ::close(fd);
    std::remove(tmp.c_str());
    errno = err;
    break;
  }
  // Errors name the target the caller asked for; the temporary file is an implementation detail.
  throw IoError("cannot open '" + path + "' for writing: " + std::strerror(errno));
}

/// Writes bytes to a temporary file beside path and renames it over path, so readers never see
/// a partial file and a failure leaves the old target (if any) untouched.
void writeAtomically(const std::string& path, const std::string& bytes) {
  // The rename would replace a device or FIFO with a regular file: `-o /dev/null` run as root
  // replaced /dev/null itself. Refused (a symbolic link to a regular file is replaced, as ever).
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode))
    throw IoError("cannot write '" + path + "': " + detail::specialKind(st.st_mode) +
                  ", not a regular file");
  std::string tmp;
  std::FILE* f = createTemporary(path, tmp);
  int err = 0;
  // In blocks, polling Ctrl-C: an interrupted write removes the temporary file (nothing
  // half-written is left, the target is untouched).
  constexpr size_t kBlock = size_t(1) << 22;
  for (size_t at = 0; at < bytes.size() && !err; at += kBlock) {
    if (core::interruptRequested()) {
      std::fclose(f);
      std::remove(tmp.c_str());
      throw core::Interrupted();
    }
    const size_t n = std::min(kBlock, bytes.size() - at);
    if (std::fwrite(bytes.data() + at, 1, n, f) != n) err = errno ? errno : EIO;
  }
  if (std::fflush(f) != 0 && !err) err = errno;
  if (std::fclose(f) != 0 && !err) err = errno;  // close reports delayed errors (disk full, NFS)
  if (!err && std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    std::remove(tmp.c_str());
    throw IoError("cannot rename the written file to '" + path + "': " + std::strerror(err));
  }
  if (err) {
    std::remove(tmp.c_str());
    throw IoError("cannot write '" + path + "': " + std::strerror(err));
  }
}

bool hasTags(const MeshData& d) {
  return !d.creaseSharpness.empty() || !d.cornerSharpness.empty() || !d.holeFaces.empty() ||
         d.tags.boundary || d.tags.fvarBoundary || d.tags.creaseMethod || d.tags.triangleRule ||
         !d.tags.unknown.empty() || !d.uvValues.empty();
}

}  // namespace

MeshData readMesh(const std::string& path, std::vector<std::string>* warnings) {
  Format format = formatOf(path);
  std::string bytes = detail::readFile(path);
  // A UTF-8 byte-order mark (Windows editors write one) would glue itself to the first keyword:
  // OBJ then skipped its first "v" line as an unknown statement and numbered every vertex one
  // off. Not for STL, whose binary header may begin with any bytes.
  if (format != Format::Stl && bytes.compare(0, 3, "\xEF\xBB\xBF") == 0) bytes.erase(0, 3);
  detail::Warnings warn(warnings);
  MeshData data;
  switch (format) {
    case Format::Obj: data = parseObj(bytes, path, warnings); break;
    case Format::Off: data = detail::parseOff(bytes, path); break;
    case Format::Ply: data = detail::parsePly(bytes, path, warn); break;
    case Format::Stl: data = detail::parseStl(bytes, path, warn); break;
  }
  data.source = path;
  return data;
}

void writeMesh(const std::string& path, const MeshData& data, bool binary,
               std::vector<std::string>* warnings) {
  Format format = formatOf(path);
  detail::validate(data, path);
  detail::Warnings warn(warnings);
  if (format != Format::Obj && hasTags(data))
    warn.once("tags", path + ": this format cannot store creases, corners, holes, options or "
                             "UVs; they were not written");
  std::string bytes;
  switch (format) {
    case Format::Obj: detail::formatObjTo(data, bytes); break;
    case Format::Off: detail::formatOff(data, bytes); break;
    case Format::Ply: detail::formatPly(data, binary, bytes); break;
    case Format::Stl: detail::formatStl(data, binary, bytes, warn, path); break;
  }
  writeAtomically(path, bytes);
}

}  // namespace lisse::io
