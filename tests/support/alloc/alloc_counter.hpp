// Counting heap allocations in a test executable: link plcrt_test_alloc, which replaces the
// global operator new/delete (all forms) with malloc/free and counts every operator new while a
// CountAllocations is alive. Used to prove that the scan path does not allocate.
#pragma once

namespace plcrt::testing {

class CountAllocations {
 public:
  CountAllocations();   // resets the count and starts counting
  ~CountAllocations();  // stops counting
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  long long count() const;  // operator new calls since construction or the last reset()
  void reset();
};

}  // namespace plcrt::testing
