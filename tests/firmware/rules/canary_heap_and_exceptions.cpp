// A deliberately bad firmware image: it allocates from the heap and throws. It exists only to
// prove that the forbidden-symbol check (cmake/CheckForbiddenSymbols.cmake) detects both; the
// test suite expects the check to fail on this image. It is never run.
#include <cstdlib>
#include <new>

volatile int g_sink = 0;

int main() {
  int* p = new int(42);
  void* q = std::malloc(16);
  g_sink = *p + (q != nullptr ? 1 : 0);
  delete p;
  std::free(q);
  if (g_sink == 7) throw 1;
  return 0;
}
