// A program that commits one memory error or one undefined behaviour on request, so that the
// sanitizer build can show its reports are fatal: `make check` would pass silently if a
// report only printed and the test went on.
//   tripwire heap | overflow | none
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  // Values come from the command line so the optimiser cannot fold the faults away.
  const int extra = static_cast<int>(std::strlen(argv[1]));
  if (std::strcmp(argv[1], "heap") == 0) {
    std::unique_ptr<int[]> a(new int[4]());
    std::printf("read %d\n", a[extra]);  // extra == 4: one past the end
  } else if (std::strcmp(argv[1], "overflow") == 0) {
    int big = std::numeric_limits<int>::max() - 7;
    big += extra;  // extra == 8: signed overflow
    std::printf("sum %d\n", big);
  } else if (std::strcmp(argv[1], "none") != 0) {
    return 2;
  }
  std::puts("survived");
  return 0;
}
