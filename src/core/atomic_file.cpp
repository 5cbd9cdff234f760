#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "core/error.h"

namespace phasefusion {
namespace fs = std::filesystem;

namespace {

std::string random_suffix() {
    static thread_local std::mt19937_64 rng{std::random_device{}()};
    return fmt::format("{:08x}", static_cast<uint32_t>(rng()));
}

[[noreturn]] void throw_io(const fs::path& path, const std::string& what) {
    throw Error(ErrorKind::Io, Where{path.string(), 0, ""},
                fmt::format("{}: {}", what, std::strerror(errno)));
}

}  // namespace

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
    fs::path dir = target_.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir))
        throw Error(ErrorKind::Io, Where{target_.string(), 0, ""},
                    fmt::format("cannot write: folder {} does not exist", dir.string()));
    temp_ = dir / ("." + target_.filename().string() + ".tmp-" + random_suffix());
    fd_   = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0) throw_io(temp_, "cannot create temporary file");
}

AtomicFile::~AtomicFile() {
    if (fd_ >= 0) {
        ::close(fd_);
        ::unlink(temp_.c_str());
    }
}

void AtomicFile::write(const void* data, size_t n_bytes) {
    PF_CHECK(fd_ >= 0, "write after commit");
    const char* p = static_cast<const char*>(data);
    while (n_bytes > 0) {
        ssize_t n = ::write(fd_, p, n_bytes);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw_io(target_, "cannot write");
        }
        p += n;
        n_bytes -= static_cast<size_t>(n);
    }
}

void AtomicFile::commit() {
    PF_CHECK(fd_ >= 0, "commit twice");
    if (::fsync(fd_) != 0) throw_io(target_, "cannot flush");
    ::close(fd_);
    fd_ = -1;
    if (::rename(temp_.c_str(), target_.c_str()) != 0) {
        int saved = errno;
        ::unlink(temp_.c_str());
        errno = saved;
        throw_io(target_, "cannot rename temporary file into place");
    }
}

void write_file_atomic(const fs::path& target, std::string_view bytes) {
    AtomicFile file(target);
    file.write(bytes);
    file.commit();
}

std::string read_file(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw_io(path, "cannot open");
    // A regular file: one allocation of its size and one read, instead of a stream growing its
    // buffer (each growth a copy plus fresh pages). Anything else (a pipe, /proc, a file that changes
    // size under us) falls back to reading until the end.
    std::error_code ec;
    const auto size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : std::uintmax_t{0};
    std::string out;
    if (!ec && size > 0) {
        out.resize(static_cast<size_t>(size));
        in.read(out.data(), static_cast<std::streamsize>(out.size()));
        if (in.bad()) throw_io(path, "cannot read");
        out.resize(static_cast<size_t>(in.gcount()));
        if (in.gcount() < static_cast<std::streamsize>(size)) return out;  // it shrank: that is all
        if (in.peek() == std::char_traits<char>::eof()) return out;
        // It grew: the rest below.
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw_io(path, "cannot read");
    if (out.empty()) return std::move(ss).str();
    return out + std::move(ss).str();
}

AtomicDirectory::AtomicDirectory(fs::path target, bool overwrite)
    : target_(std::move(target)), overwrite_(overwrite) {
    if (fs::exists(target_) && !overwrite_)
        throw Error(ErrorKind::BadInput, Where{target_.string(), 0, ""},
                    "output folder exists already; remove it or pass --force to replace it");
    fs::path parent = fs::absolute(target_).parent_path();
    if (!fs::is_directory(parent))
        throw Error(ErrorKind::Io, Where{target_.string(), 0, ""},
                    fmt::format("cannot create: folder {} does not exist", parent.string()));
    temp_ = parent / ("." + target_.filename().string() + ".tmp-" + random_suffix());
    std::error_code ec;
    if (!fs::create_directory(temp_, ec)) throw_io(temp_, "cannot create temporary folder");
}

AtomicDirectory::~AtomicDirectory() {
    if (!committed_) {
        std::error_code ec;
        fs::remove_all(temp_, ec);
    }
}

void AtomicDirectory::commit() {
    std::error_code ec;
    if (fs::exists(target_)) {
        // Move the old tree aside first so a failed rename never loses both.
        fs::path old = temp_.string() + ".old";
        fs::rename(target_, old, ec);
        if (ec) throw Error(ErrorKind::Io, Where{target_.string(), 0, ""}, "cannot replace: " + ec.message());
        fs::rename(temp_, target_, ec);
        if (ec) {
            fs::rename(old, target_);
            throw Error(ErrorKind::Io, Where{target_.string(), 0, ""},
                        "cannot rename into place: " + ec.message());
        }
        fs::remove_all(old, ec);
    } else {
        fs::rename(temp_, target_, ec);
        if (ec)
            throw Error(ErrorKind::Io, Where{target_.string(), 0, ""},
                        "cannot rename into place: " + ec.message());
    }
    committed_ = true;
}

}  // namespace phasefusion
