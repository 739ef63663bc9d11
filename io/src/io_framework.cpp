#include "plcrt/io/standard.hpp"

namespace plcrt {

// Module types are registered here by the I/O framework (issue 4).
void register_standard_io(IoRegistry& r) { (void)r; }

}  // namespace plcrt
