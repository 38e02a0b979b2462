// One run per output folder: two runs writing one folder at once interleave their frames under one
// index and damage each other's files. The run holds <folder>/.caldera.lock (flock, released by
// the kernel when the process ends, however it ends) and writes its process id and host into it.
#pragma once
#include <mpi.h>

#include <iosfwd>
#include <string>

namespace caldera {

class OutputLock {
 public:
  // Collective; rank 0 creates the folder and takes the lock. Throws InputError on every rank when
  // another process holds it, naming its pid and host. A lock file left by a run that is gone (a
  // crash, SIGKILL: the flock went with it) is taken over, with a note to `notes` on rank 0.
  OutputLock(MPI_Comm comm, const std::string& folder, std::ostream& notes);
  ~OutputLock();  // removes the lock file and releases the lock
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  static std::string fileIn(const std::string& folder) { return folder + "/.caldera.lock"; }

 private:
  std::string path_;
  int fd_ = -1;            // rank 0 only
  bool created_ = false;   // the folder did not exist before the lock
};

}  // namespace caldera
