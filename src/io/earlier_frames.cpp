#include "io/earlier_frames.hpp"
#include "core/petsc_check.hpp"

#include "core/error.hpp"
#include "io/hdf5_file.hpp"

#include <algorithm>
#include <filesystem>
#include <regex>
#include <system_error>

namespace caldera {

namespace fs = std::filesystem;

std::vector<std::string> earlierRunFiles(const std::string& directory) {
  static const std::regex frame("frame_[0-9]{5,}\\.h5");
  static const std::regex other("(frame_[0-9]{5,}\\.h5|particles\\.xdmf|checkpoint\\.h5)\\.tmp|particles\\.xdmf|checkpoint\\.h5");
  std::vector<std::string> files;
  bool frames = false;
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) return files;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    const std::string name = entry.path().filename().string();
    const bool isFrame = std::regex_match(name, frame);
    frames |= isFrame;
    if (isFrame || std::regex_match(name, other)) files.push_back(name);
  }
  if (!frames) return {};  // no frame: nothing of an earlier run's output would mix with ours
  std::sort(files.begin(), files.end());
  return files;
}

std::size_t clearEarlierRun(MPI_Comm comm, const std::string& directory, const std::string& scene_file,
                            bool overwrite, bool remove) {
  int rank = 0;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  std::vector<std::string> files;
  h5::agree(comm, [&] {
    if (rank != 0) return;
    files = earlierRunFiles(directory);
    if (files.empty()) return;
    std::vector<std::string> frames;
    for (const std::string& f : files)
      if (f.rfind("frame_", 0) == 0 && f.size() > 3 && f.compare(f.size() - 3, 3, ".h5") == 0) frames.push_back(f);
    if (!overwrite)
      throw InputError(scene_file + ": output.directory " + directory + " holds " + std::to_string(frames.size()) +
                       " frame(s) of an earlier run (" + frames.front() +
                       (frames.size() > 1 ? " ... " + frames.back() : std::string()) +
                       "); a new run would mix with them. Run with --overwrite to remove them (and its "
                       "particles.xdmf and checkpoint.h5) first, choose another output.directory, or "
                       "continue that run with caldera restart");
    if (!remove) return;
    for (const std::string& f : files) {
      std::error_code ec;
      fs::remove(fs::path(directory) / f, ec);
      if (ec) throw std::runtime_error("--overwrite: cannot remove " + (fs::path(directory) / f).string() + ": " + ec.message());
    }
  });
  return files.size();  // rank 0's count; the others' is 0
}

}  // namespace caldera
