// Compiled and linked with `pkg-config --cflags --libs caldera` alone (tests/scripted/install.sh).
#include <caldera/material/model.hpp>

#include <cstdio>

int main() {
  std::printf("%s\n", caldera::henckyModelNames(", ").c_str());
  return 0;
}
