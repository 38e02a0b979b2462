// The step sizes of a frame or a run, for the console: the frame line's typical (median) and
// smallest step, the summary's smallest and largest. A step shortened only to land on the frame
// time is counted in the median but left out of the smallest and the largest, which say what the
// stability limit did (unless such steps are all there is). Every rank has the same dt, so every
// rank holds the same figures.
#pragma once
#include <algorithm>
#include <limits>
#include <vector>

namespace caldera {

class StepSizes {
 public:
  explicit StepSizes(bool keep_all) : keep_(keep_all) {}  // keep_all: for the median (a frame's steps)
  void add(double dt, bool closing) {
    if (keep_) all_.push_back(dt);
    Range& r = closing ? closing_ : stable_;
    r.low = std::min(r.low, dt);
    r.high = std::max(r.high, dt);
  }
  // The median of the steps added (the upper one of an even count); 0 before any or without keep_all.
  double median() const {
    std::vector<double> v(all_);
    if (v.empty()) return 0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
  double smallest() const { return stable_.high > 0 ? stable_.low : closing_.high > 0 ? closing_.low : 0; }
  double largest() const { return stable_.high > 0 ? stable_.high : closing_.high; }

 private:
  struct Range {
    double low = std::numeric_limits<double>::infinity(), high = 0;
  };
  bool keep_;
  std::vector<double> all_;
  Range stable_, closing_;
};

}  // namespace caldera
