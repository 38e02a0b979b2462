#include "io/output_lock.hpp"
#include "core/petsc_check.hpp"

#include "core/error.hpp"
#include "io/hdf5_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <stdexcept>

namespace caldera {
namespace {

std::string contents(int fd) {
  std::string s;
  char buf[256];
  ssize_t n;
  if (::lseek(fd, 0, SEEK_SET) < 0) return s;
  while ((n = ::read(fd, buf, sizeof buf)) > 0 && s.size() < 4096) s.append(buf, static_cast<std::size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string hostName() {
  char host[256] = "";
  ::gethostname(host, sizeof host - 1);
  return host;
}

}  // namespace

OutputLock::OutputLock(MPI_Comm comm, const std::string& folder, std::ostream& notes) : path_(fileIn(folder)) {
  int rank = 0;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  h5::agree(comm, [&] {
    if (rank != 0) return;
    std::error_code ec;
    created_ = !std::filesystem::exists(folder);
    std::filesystem::create_directories(folder, ec);
    if (ec || !std::filesystem::is_directory(folder))
      throw InputError("output directory " + folder + " cannot be created: " +
                       (ec ? ec.message() : "exists and is not a directory"));
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error("cannot open the lock file " + path_ + ": " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string holder = contents(fd);
      ::close(fd);
      if (err != EWOULDBLOCK) throw std::runtime_error("cannot lock " + path_ + ": " + std::strerror(err));
      throw InputError("output directory " + folder + " is in use by another run (" +
                       (holder.empty() ? std::string("its lock file is still empty") : holder) + "; lock file " +
                       path_ + "): wait for it to end, or give this run another output.directory");
    }
    const std::string stale = contents(fd);
    if (!stale.empty())
      notes << "caldera: taking over the lock of " << folder << " left by a run that ended without releasing it ("
            << stale << ")\n";
    const std::string mine = "pid " + std::to_string(::getpid()) + " on host " + hostName() + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, mine.data(), mine.size(), 0) != static_cast<ssize_t>(mine.size())) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error("cannot write the lock file " + path_ + ": " + std::strerror(err));
    }
    fd_ = fd;
  });
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still holding it: a run waiting to take over finds no stale note
  ::close(fd_);
  // A run refused before it wrote anything leaves no folder behind (rmdir keeps a folder with files).
  if (created_) ::rmdir(path_.substr(0, path_.size() - std::string("/.caldera.lock").size()).c_str());
}

}  // namespace caldera
