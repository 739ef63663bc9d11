// Replaces the global allocation functions of plcrt_test_fuzzy to count allocations while
// fuzzy_test::g_count is set (kept in its own translation unit so that no inlined new/delete
// pair of another file is mixed with malloc/free).
#include <cstdlib>
#include <new>

namespace fuzzy_test {
std::size_t g_allocs = 0;
bool g_count = false;
}  // namespace fuzzy_test

void* operator new(std::size_t n) {
  if (fuzzy_test::g_count) ++fuzzy_test::g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (fuzzy_test::g_count) ++fuzzy_test::g_allocs;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
